"""The recording store, read-only, against `persuade store info` and the
store's own counts."""
import numpy as np
import pytest

import persuade
from conftest import cli_error


@pytest.fixture(scope="module")
def store(demo):
    return persuade.Store(demo / "study.sqlite")


def test_counts_match_cli(store, cli_json, demo):
    info = cli_json("store", "info", demo / "study.sqlite")
    counts = store.counts()
    for key in ("subjects", "sessions", "samples", "messages", "calibrations"):
        assert counts[key] == info[key], key


def test_subjects_sessions_trials(store):
    subjects = store.subjects()
    assert len([s for s in subjects if s["status"] == "included"]) == 4
    sessions = store.sessions()
    assert {s["subject"] for s in sessions} <= {s["code"] for s in subjects}
    trials = store.trials()
    assert len(trials) == store.counts()["complete_trials"]
    assert all(t["status"] == "complete" for t in trials)
    assert len(store.trials(all_attempts=True)) >= len(trials)
    df = trials.to_pandas()
    assert {"subject", "method", "onset_us", "offset_us"} <= set(df.columns)
    assert store.trial(trials[0]["id"])["id"] == trials[0]["id"]
    assert store.study()["name"]


def test_samples_messages_calibrations(store):
    session = store.sessions()[0]["id"]
    s = store.samples(session)
    assert s.time_us.dtype == np.int64 and s.flags.dtype == np.uint32
    assert len(s.time_us) > 100 and np.all(np.diff(s.time_us) > 0)
    assert set(s.to_pandas().columns) >= {"time_us", "x", "y", "pupil", "flags", "confidence"}
    # the simulated tracker reports no confidence
    assert s.confidence.dtype == np.float64 and np.all(np.isnan(s.confidence))
    window = store.samples(session, from_us=int(s.time_us[10]), to_us=int(s.time_us[20]))
    assert list(window.time_us) == list(s.time_us[10:20])
    g = store.gaze(session)
    assert len(g.time_us) == len(s.time_us)
    assert len(store.messages(session)) > 0
    calibrations = store.calibrations(session)
    assert calibrations and len(calibrations[0]["points"]) > 0
    assert isinstance(store.validations(session), list)


def test_trial_gaze_is_the_trial_window(store):
    t = store.trials()[0]
    g = store.trial_gaze(t["id"])
    assert g.time_us[0] >= t["onset_us"] and g.time_us[-1] < t["offset_us"]
    assert len(store.messages(t["session_id"], trial=t["id"])) >= 1


def test_unknown_ids(store):
    with pytest.raises(persuade.InputError, match="no session with id 99999"):
        store.samples(99999)
    with pytest.raises(persuade.InputError, match="no trial with id 99999"):
        store.trial_gaze(99999)


def test_not_a_store_message_matches_cli(cli, tmp_path):
    fake = tmp_path / "fake.sqlite"
    fake.write_text("subject,trial\n")
    with pytest.raises(persuade.InputError) as e:
        persuade.Store(fake)
    assert str(e.value) == cli_error(cli, "store", "info", fake)
    with pytest.raises(persuade.InputError) as e:
        persuade.Store(tmp_path / "missing.sqlite")
    assert str(e.value) == cli_error(cli, "store", "info", tmp_path / "missing.sqlite")
    with pytest.raises(persuade.InputError, match="check: expected none, quick or full"):
        persuade.Store(fake, check="thorough")


def test_store_opened_read_only(demo):
    import hashlib
    path = demo / "study.sqlite"
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    s = persuade.Store(path, check="full")
    s.samples(s.sessions()[0]["id"])
    del s
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before


def test_two_threads_on_one_store_never_crash(store, demo):
    """The long reads release the GIL: a second thread on the same Store gets
    a RunError, never a shared SQLite connection; one Store per thread works."""
    import threading
    session = store.sessions()[0]["id"]
    errors, done = [], []

    def read(s):
        for _ in range(20):
            try:
                done.append(len(s.samples(session).time_us))
            except persuade.RunError as e:
                errors.append(str(e))

    threads = [threading.Thread(target=read, args=(store,)) for _ in range(3)]
    threads.append(threading.Thread(target=read, args=(persuade.Store(demo / "study.sqlite"),)))
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert done and len(set(done)) == 1
    assert all("used from two threads at once" in e for e in errors)
