"""A model trained on the user's own pairs (``mien model build --pairs``) in the editor and
``mien animate``: its expressions, including ones beyond the six (CK+'s contempt)."""
import subprocess
import sys

import numpy as np
import pytest

from app.animation import ExpressionModel, default_model, load_model, model_labels
from app.data.pairs import EXPRESSIONS
from app.data.simulate.generator import simulate_database
from app.document import commands
from app.document.solver import ModelSolver
from app.document.state import PhotoInfo
from app.paths import assets_dir, sample_photo

HAND = assets_dir() / "samples" / "hopper.hand.face80.json"


@pytest.fixture(scope="module")
def own_model_file(tmp_path_factory):
    """Simulated pairs whose disgust is called contempt, as a user's own set might name it."""
    pairs = simulate_database(people=10, seed=4, labels=("happy", "disgust", "surprise"))
    labels = np.where(pairs.label == "disgust", "contempt", pairs.label)
    path = tmp_path_factory.mktemp("own") / "own.npz"
    ExpressionModel().fit(pairs.neutral, pairs.expression, labels=labels).save(path)
    return path


def _mien(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "app", *map(str, args)], capture_output=True, text=True, cwd=cwd)


def test_labels_keep_the_usual_order_then_the_others(own_model_file):
    assert model_labels(load_model(own_model_file)) == ("happy", "surprise", "contempt")
    assert model_labels(default_model()) == EXPRESSIONS
    assert load_model(own_model_file) is load_model(str(own_model_file))      # read once
    with pytest.raises(ValueError, match="no such expression model file"):
        load_model(own_model_file.with_name("absent.npz"))
    with pytest.raises(ValueError, match="a folder, not an expression model file"):
        load_model(own_model_file.parent)
    with pytest.raises(ValueError, match="not an expression model"):
        load_model(assets_dir() / "asm" / "face80_sim.npz")               # the landmarker's model
    ar22 = own_model_file.with_name("ar22.npz")
    pairs = simulate_database(people=6, seed=4, labels=("happy",))
    from app.landmarks import convert

    ExpressionModel(layout="ar22").fit(convert(pairs.neutral, "face80", "ar22"),
                                       convert(pairs.expression, "face80", "ar22"), labels=pairs.label).save(ar22)
    with pytest.raises(ValueError, match="a model of the ar22 layout, and this needs face80"):
        load_model(ar22)
    assert load_model(ar22, layout=None).layout_.name == "ar22"


def test_the_editor_offers_and_mixes_the_models_own_expressions(own_model_file):
    from app.jobs.landmarks import sample_landmarks

    solver = ModelSolver(load_model(own_model_file))
    assert solver.labels() == ("happy", "surprise", "contempt")
    neutral = sample_landmarks()[0]
    state = commands.place_landmarks(commands.open_photo(PhotoInfo("/nowhere/hopper.png", "0" * 64, 400, 440)),
                                     neutral, "test", solver)
    s = commands.set_mix_weight(state, "contempt", 1.0, solver)
    assert s.mix.name == "contempt 1" and np.abs(np.asarray(s.face) - neutral).max() > 1.0


def test_animate_with_the_users_model(own_model_file, tmp_path):
    out = tmp_path / "contempt.gif"
    r = _mien("animate", sample_photo(), "--landmarks", HAND, "--expression", "contempt", "--frames", 3,
              "--size", 128, "--expression-model", own_model_file, "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.is_file()
    # The shipped model has no contempt, and a model file that is not there is named: one line each.
    for extra, message in (([], "unknown expression 'contempt' (known: happy, anger"),
                           (["--expression-model", tmp_path / "absent.npz"], "no such expression model file")):
        r = _mien("animate", sample_photo(), "--landmarks", HAND, "--expression", "contempt", "--frames", 3,
                  *extra, "-o", tmp_path / "x.gif")
        assert r.returncode == 2 and message in r.stderr and r.stderr.strip().count("\n") == 0, r.stderr
    assert not (tmp_path / "x.gif").exists()


def test_edit_names_a_missing_model_before_anything_else(tmp_path):
    r = _mien("edit", "--expression-model", tmp_path / "absent.npz")
    assert r.returncode == 2 and "no such expression model file" in r.stderr and "Traceback" not in r.stderr


def test_a_session_with_an_expression_the_shipped_model_lacks_opens_without_it(own_model_file, tmp_path):
    from app.document.session import read_photo_info, read_session, restore, save_session
    from app.jobs.landmarks import sample_landmarks

    photo = tmp_path / "hopper.png"
    photo.write_bytes(sample_photo().read_bytes())
    _, info = read_photo_info(photo)
    own = ModelSolver(load_model(own_model_file))
    state = commands.place_landmarks(commands.open_photo(info), sample_landmarks()[0], "test", own)
    state = commands.set_mix_weight(state, "contempt", 0.7, own)
    path = tmp_path / "s.mien.json"
    save_session(path, state)
    loaded = read_session(path)
    assert loaded.state.mix.parts == (("contempt", 0.7),)
    assert restore(loaded, own).mix.parts == (("contempt", 0.7),)
    heard = []
    shipped = restore(loaded, ModelSolver(), warn=heard.append)
    assert shipped.mix is None and heard == ["the expression model has no contempt: left out of the mix"]
