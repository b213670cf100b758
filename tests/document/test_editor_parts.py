"""The editor's composition (no display): the job runner, the one change event, the action table."""

from __future__ import annotations

import threading

import pytest

from app.jobs.runner import Cancelled, Jobs


def never(*args):
    raise AssertionError(f"a callback that should not run ran with {args}")


@pytest.fixture(scope="module")
def solver():
    from app.document.solver import ModelSolver

    return ModelSolver()


@pytest.mark.parametrize("background", [False, True])
def test_a_job_hands_its_result_to_its_own_callback_at_the_next_pump(background):
    jobs, done, failed = Jobs(background), [], []
    job = jobs.start("square", lambda job: 7 * 7, done.append, failed.append)
    job.future.result(timeout=5)
    assert done == [] and "square" in jobs, "nothing is applied before pump()"
    jobs.pump()
    assert done == [49] and failed == [] and len(jobs) == 0 and job.seconds >= 0


@pytest.mark.parametrize("background", [False, True])
def test_a_failing_job_hands_its_error_to_its_error_callback(background):
    jobs, done, failed = Jobs(background), [], []
    job = jobs.start("bad", lambda job: 1 / 0, done.append, failed.append)
    job.future.exception(timeout=5)
    jobs.pump()
    assert done == [] and len(failed) == 1 and isinstance(failed[0], ZeroDivisionError)


def test_a_callback_runs_on_the_thread_that_pumps():
    jobs, where = Jobs(background=True), []
    job = jobs.start("where", lambda job: threading.get_ident(), lambda worker: where.append((worker,
                     threading.get_ident())), never)
    job.future.result(timeout=5)
    jobs.pump()
    (worker, pumping), = where
    assert worker != pumping == threading.get_ident()


def test_a_cancelled_job_stops_at_its_next_report_and_says_so():
    jobs, failed, started = Jobs(background=True), [], threading.Event()
    go_on = threading.Event()

    def work(job):
        for n in range(1000):
            job.report(n, 1000)
            started.set()
            go_on.wait(5)
        return "finished"

    job = jobs.start("export", work, never, failed.append)
    assert started.wait(5)
    assert 0.0 <= job.fraction < 1.0
    job.cancel()
    go_on.set()
    job.future.exception(timeout=5)
    jobs.pump()
    assert len(failed) == 1 and isinstance(failed[0], Cancelled)


def test_a_discarded_job_and_a_replaced_one_are_never_applied():
    jobs, done = Jobs(background=False), []
    jobs.start("sketch", lambda job: "old", done.append, never)
    jobs.start("sketch", lambda job: "new", done.append, never)      # same name: replaces the old one
    jobs.start("landmarks", lambda job: "gone", done.append, never)
    jobs.discard("landmarks")
    jobs.pump()
    assert done == ["new"]


def test_the_editor_announces_each_change_once_by_name(solver):
    from app.document import commands
    from app.document.editor import CHANGES, Editor

    ed = Editor(solver=solver, background=False)
    heard = []
    ed.subscribe(heard.append)
    ed.say("hello")
    assert heard == ["status"]
    heard.clear()
    assert not ed.do(commands.set_mode, "nonsense")            # refused: the view shows the state's own again
    assert heard[0] == "refused" and set(heard) <= {"refused", "status"}
    with pytest.raises(KeyError):
        ed.changed("everything")
    assert set(CHANGES) >= {"state", "status", "pointer", "photo", "preview", "playback", "export", "refused"}


def test_the_view_redraws_something_for_every_change_the_document_names():
    from app.document.editor import CHANGES
    from app.ui.drawing import REDRAWS

    assert set(CHANGES) <= set(REDRAWS), "a change the view would not know how to redraw"
    assert set(REDRAWS) - set(CHANGES) == {"layout"}, "the window's own change"


def test_every_action_of_the_table_is_a_method_of_the_editor_or_the_window(solver):
    from app.document.actions import ACTIONS, bound
    from app.document.editor import Editor
    from app.ui.window_actions import WindowActions

    ed = Editor(solver=solver, background=False)
    window = type("Window", (), {"editor": ed})()
    targets = {"editor": ed, "window": WindowActions(window)}
    for action in ACTIONS:
        assert callable(bound(action, targets)), action.name
    assert bound(next(a for a in ACTIONS if a.name == "files.save_landmarks"), targets) == ed.files.save_landmarks
