"""Batches on a Dask cluster (``--cluster``): the outputs, lines and exit status of ``--jobs 1``.

An in-process ``distributed.LocalCluster`` (two workers of one thread) stands in for the
machines; the killed-worker test starts two worker processes of its own.
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

from app.cli.main import main
from app.paths import sample_photo

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as local:
        yield local


@pytest.fixture(scope="module")
def photos(tmp_path_factory) -> Path:
    import cv2

    folder = tmp_path_factory.mktemp("photos")
    image = cv2.imread(str(sample_photo()))
    for k, scale in enumerate((0.5, 0.6, 0.7)):
        picture = cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        assert cv2.imwrite(str(folder / f"face{k}.{'jpg' if k == 1 else 'png'}"),
                           cv2.flip(picture, 1) if k == 2 else picture)
    (folder / "broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 not a whole jpeg")
    return folder


def _run(capfd, *argv) -> tuple[int, list[str], str]:
    code = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    lines = [line for line in err.splitlines() if "error" in line]
    return code, lines, out.strip().splitlines()[-1].rsplit(", in ", 1)[0]


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _same_as_jobs_1(capfd, tmp_path, cluster, *argv, send_bytes=False):
    here = _run(capfd, *argv, "-o", f"{tmp_path / 'here'}/", "--jobs", "1")
    extra = ["--cluster-send-bytes"] if send_bytes else []
    there = _run(capfd, *argv, "-o", f"{tmp_path / 'there'}/", "--cluster", cluster.scheduler_address, *extra)
    assert there == here
    assert _files(tmp_path / "there") == _files(tmp_path / "here")
    return there


@pytest.mark.parametrize("send_bytes", [False, True], ids=["shared-path", "bytes"])
def test_landmarks_on_a_cluster_are_those_of_one_local_worker(capfd, tmp_path, cluster, photos, send_bytes):
    code, errors, summary = _same_as_jobs_1(capfd, tmp_path, cluster, "landmark", photos, send_bytes=send_bytes)
    assert code == 1 and summary == "3 written, 0 skipped (already there), 1 failed"
    assert len(errors) == 1 and str(photos / "broken.jpg") in errors[0] and "not a readable image" in errors[0]
    again = _run(capfd, "landmark", photos, "-o", f"{tmp_path / 'there'}/", "--cluster", cluster.scheduler_address)
    assert again[0] == 1 and again[2] == "0 written, 3 skipped (already there), 1 failed"


def test_a_model_file_is_sent_with_the_bytes(capfd, tmp_path, cluster, photos):
    from app.asm.landmarker import default_model_path

    code, errors, _ = _same_as_jobs_1(capfd, tmp_path, cluster, "landmark", photos, "--model",
                                      default_model_path(), send_bytes=True)
    assert code == 1 and len(errors) == 1


@pytest.mark.parametrize("fmt, send_bytes", [("gif", False), ("png", True)])
def test_animations_on_a_cluster_are_those_of_one_local_worker(capfd, tmp_path, cluster, photos, fmt, send_bytes):
    code, errors, summary = _same_as_jobs_1(capfd, tmp_path, cluster, "animate", photos, "--expression", "happy",
                                            "--frames", "3", "--size", "64", "--format", fmt,
                                            send_bytes=send_bytes)
    assert code == 1 and summary.startswith("3 written") and len(errors) == 1
    names = sorted(p.name for p in (tmp_path / "there").iterdir())
    assert names == [f"face{k}_happy{'.gif' if fmt == 'gif' else ''}" for k in range(3)]


def test_without_the_extra_the_line_says_how_to_install_it(capfd, tmp_path, photos, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    code = main(["landmark", str(photos), "-o", f"{tmp_path}/", "--cluster", "tcp://127.0.0.1:8786"])
    err = capfd.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "pip install 'mien[cluster]'" in err[0]


@pytest.mark.parametrize("address, says", [("tcp://127.0.0.1:1", "cannot reach the Dask scheduler"),
                                           ("nonsense", "not a Dask scheduler's address"),
                                           ("http://host:8786", "unknown scheme http://"),
                                           ("tcp://127.0.0.1:70000", "port 70000")])
def test_a_bad_address_is_one_line(capfd, tmp_path, photos, address, says):
    for argv in (["landmark", str(photos), "-o", f"{tmp_path}/out/"],
                 ["asm", "train", "--simulated", "--count", "10", "-o", str(tmp_path / "m.npz")]):
        code = main([*argv, "--cluster", address])
        err = capfd.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and says in err[0], err
    assert not (tmp_path / "m.npz").exists()


def test_a_scheduler_without_workers_is_one_line(capfd, tmp_path, photos, monkeypatch):
    from app.jobs import cluster as cluster_module

    monkeypatch.setattr(cluster_module, "WORKERS_SECONDS", 0.5)
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as empty:
        code = main(["landmark", str(photos), "-o", f"{tmp_path}/", "--cluster", empty.scheduler_address])
    err = capfd.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "has no workers" in err[0] and "dask worker" in err[0]


def test_renders_on_a_cluster_are_the_local_renders(cluster):
    """``mien asm train --simulated --cluster``'s renders: a set made there holds, face for face,
    what this process renders (three of its faces checked, to keep the test short)."""
    import pickle

    from app.asm.simulated import _render_one, render_training_set
    from app.jobs.cluster import ordered_map

    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        greys, shapes, detections, metas = render_training_set(10, seed=5, share_3d=0.0, mapper=ordered_map(client))
    assert len(greys) == len(shapes) == len(detections) == 10
    for index in (0, 4, 9):
        grey, points, detection, meta = _render_one((5, index, False))
        assert np.array_equal(greys[index], grey) and np.array_equal(shapes[index], points)
        assert pickle.dumps(detections[index]) == pickle.dumps(detection)
        assert pickle.dumps(metas[index]) == pickle.dumps(meta)


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="kills a worker process")
def test_a_worker_killed_mid_batch_costs_only_a_retry(tmp_path, photos):
    """Two worker processes; the first photo back kills one of them (SIGKILL): its photos run again
    on the other (and on the one its nanny restarts), and every output is as one local worker's."""
    from app.jobs.batch import photo_tasks, run_batch
    from app.jobs.cluster import ClusterRunner
    from app.jobs.landmark_file import LANDMARK_JOB, batch_target

    many = tmp_path / "many"
    many.mkdir()
    for k in range(12):
        (many / f"p{k:02d}.png").write_bytes((photos / f"face{k % 3}.{'jpg' if k % 3 == 1 else 'png'}").read_bytes())
    here = run_batch(photo_tasks(many, tmp_path / "here", LANDMARK_JOB, batch_target))
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as two, \
            distributed.Client(two.scheduler_address, set_as_default=False) as client:
        client.wait_for_workers(2, timeout=60)
        pids = client.run(os.getpid)
        killed = []

        def kill_one(done, total):
            if not killed:
                worker = max(pids)                           # either: both hold photos by now
                killed.append(worker)
                os.kill(pids[worker], signal.SIGKILL)

        there = run_batch(photo_tasks(many, tmp_path / "there", LANDMARK_JOB, batch_target), progress=kill_one,
                          runner=ClusterRunner(client))
    assert killed and not there.failed and len(there.done) == len(here.done) == 12
    assert _files(tmp_path / "there") == _files(tmp_path / "here")


def test_workers_that_do_not_see_the_folder_are_told_in_one_line(cluster, tmp_path):
    from app.jobs.cluster import ClusterRunner

    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        with pytest.raises(ValueError, match="2 of 2 Dask workers do not see .* --cluster-send-bytes"):
            ClusterRunner(client)._workers_see(tmp_path / "only-here" / "a.png")


@pytest.mark.parametrize("argv, says", [
    (["landmark", "{photo}", "-o", "{out}/x.json", "--cluster", "tcp://127.0.0.1:1"], "for a folder of photos"),
    (["animate", "{photo}", "--expression", "happy", "-o", "{out}/x.gif", "--cluster", "tcp://127.0.0.1:1"],
     "for a folder of photos"),
    (["landmark", "{folder}", "-o", "{out}/", "--cluster", "tcp://127.0.0.1:1", "--jobs", "2"], "--jobs is for local"),
    (["landmark", "{folder}", "-o", "{out}/", "--cluster-send-bytes"], "goes with --cluster"),
])
def test_options_that_cannot_apply_are_refused_in_one_line(tmp_path, capsys, argv, says):
    from app.cli.main import main
    from app.paths import sample_photo

    folder = tmp_path / "photos"
    folder.mkdir()
    values = {"photo": str(sample_photo()), "out": str(tmp_path), "folder": str(folder)}
    assert main([a.format(**values) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err
