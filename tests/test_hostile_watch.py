"""The watch of the hostile-input tests sees what an unsafe loader would do (so its zeros mean something)."""

import pickle

from tests.hostile import HostileCase, gadget_pickle, run_case


def _probe(act):
    return HostileCase("watch/probe", lambda s: lambda: act(s))


def test_an_unpickled_gadget_counts_as_executed(tmp_path):
    """pickle.loads of a gadget is seen through the audit hook and by its marker file."""
    outcome = run_case(_probe(lambda s: pickle.loads(gadget_pickle(s.marker)) and None), tmp_path)
    assert any("pickle.find_class" in e for e in outcome.executed)
    assert any("os.system" in e for e in outcome.executed) and any("marker" in e for e in outcome.executed)


def test_reading_the_secret_counts_as_an_outside_read(tmp_path):
    """Opening the file outside the case's folder is seen."""
    outcome = run_case(_probe(lambda s: s.secret.read_bytes() and None), tmp_path)
    assert outcome.outside_reads and outcome.outside_reads[0].endswith("secret.png")


def test_copying_the_secret_into_the_output_counts_too(tmp_path):
    """The secret's bytes in anything written under out/ count as an outside read (a C library may read unseen)."""

    def leak(s):
        with s.secret.open("rb") as f:  # noqa: F841 - the read itself is also seen
            (s.out / "copy.bin").write_bytes(f.read())

    outcome = run_case(_probe(leak), tmp_path)
    assert any(p.endswith("copy.bin") for p in outcome.outside_reads)


def test_an_escaping_exception_counts_as_a_traceback(tmp_path):
    """An exception out of the loader is a traceback, and an accepted input fails a case that expects refusal."""
    outcome = run_case(_probe(lambda s: 1 / 0), tmp_path)
    assert "ZeroDivisionError" in outcome.traceback
    accepted = run_case(_probe(lambda s: None), tmp_path / "b")
    assert accepted.problems(expect_error=True) and not accepted.problems(expect_error=False)
