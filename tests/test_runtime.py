"""Process-wide settings made by Mien's entry points (``app.runtime``), and only by them."""

import subprocess
import sys

import pytest

# A landmark search in a fresh process, after a warm-up fit: minor page faults per search.
SEARCH_FAULTS = """
import resource, sys
from app.runtime import configure_process
configure_process()
from app.asm import Landmarker
from app.paths import sample_photo
lm = Landmarker.default()
lm.fit(str(sample_photo()))
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(3):
    lm.fit(str(sample_photo()))
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / 3)
"""


def _faults_per_search(env_extra: dict) -> float:
    import os

    # glibc's variables another test's library left in this process (Dask sets MALLOC_TRIM_THRESHOLD_)
    # would make Mien leave malloc alone: the child gets exactly what the test says
    env = {k: v for k, v in os.environ.items() if not (k.startswith("MALLOC_") and k.endswith("_"))}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", SEARCH_FAULTS], capture_output=True, text=True, env=env,
                         check=True, timeout=120)
    return float(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc settings only")
def test_a_search_reuses_freed_memory_instead_of_faulting_it_in():
    # MALLOC_PERTURB_=0 changes nothing in glibc but makes Mien leave malloc alone.
    default = _faults_per_search({"MALLOC_PERTURB_": "0"})
    if default < 200:
        pytest.skip(f"this C library reuses freed memory by default ({default:.0f} faults per search)")
    assert _faults_per_search({}) < 0.1 * default


def test_importing_the_library_changes_no_process_setting():
    import os

    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                           "MKL_NUM_THREADS")}
    code = "import os, app.animation, app.asm; print(os.environ.get('OPENBLAS_NUM_THREADS'))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "None"
    code = "import os; from app.cli.main import main; main(['layouts']); print(os.environ['OPENBLAS_NUM_THREADS'])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip().splitlines()[-1] == "1"
