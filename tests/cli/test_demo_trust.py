"""The demo says when a harmonic case is not a settled number, and does not exit 0 then.

Cheap stand-ins for the expensive parts (a real SweepResult with its trust marks set, dynamic
tests as plain records); the whole demo runs in tests/cli/test_demo.py.
"""

from types import SimpleNamespace

import numpy as np

from hdm_mj.cli import main
from hdm_mj.rig.lanes import SETTLED, UNSETTLED
from hdm_mj.rig.results import SweepResult
from hdm_mj.workflows import demo as demo_workflow
from hdm_mj.workflows.demo import DemoResult


def _demo(status, errors, dynamic_settled=True):
    F = np.array([5.0, 9.43, 9.43, 50.0])
    res = SweepResult("m", "time", F, np.array([1e-4, 1e-4, 1e-3, 1e-3]), np.full(4, 800.0), np.full(4, 3e5 + 1e5j),
                      status=np.array(status), error_estimate=np.array(errors))
    dyn = [SimpleNamespace(settled=dynamic_settled, freq_hz=10.0, amp_m=1e-3, error_estimate=2e-6 if dynamic_settled
                           else np.inf, status_name="settled" if dynamic_settled else "unsettled")]
    return DemoResult(model=None, static=None, dynamic=dyn, sweep=SimpleNamespace(result=res, wall_s=0.0), scene=None)


def test_all_settled_is_said_with_the_largest_error():
    lines = _demo([SETTLED] * 4, [1e-6, 3e-6, 2e-6, 1e-7]).trust_lines()
    assert lines == ["  harmonic cases             all 5 settled (largest estimated error of K* 3.0e-06)"]


def test_unsettled_cases_are_counted_and_the_worst_is_named():
    d = _demo([SETTLED, SETTLED, UNSETTLED, SETTLED], [1e-6, 3e-6, np.inf, 1e-7], dynamic_settled=False)
    assert [b[:4] for b in d.untrusted()] == [("dynamic test", 10.0, 1.0, "unsettled"), ("sweep", 9.43, 1.0, "unsettled")]
    text = "\n".join(d.trust_lines())
    assert "2 of 5 NOT settled" in text and "worst: dynamic test 10 Hz, 1 mm: unsettled" in text


def test_the_demo_exits_3_naming_the_worst_case_when_a_case_did_not_settle(tmp_path, capsys, monkeypatch):
    class Fake(DemoResult):
        def summary(self):
            return "\n".join(["summary", *self.trust_lines()])

    bad = _demo([SETTLED, SETTLED, UNSETTLED, SETTLED], [1e-6, 3e-6, np.inf, 1e-7])
    fake = Fake(**{k: getattr(bad, k) for k in ("model", "static", "dynamic", "sweep", "scene")})
    monkeypatch.setattr(demo_workflow, "run_demo", lambda out, **kw: fake)
    assert main(["demo", "--out", str(tmp_path)]) == 3
    captured = capsys.readouterr()
    assert "1 of 5 NOT settled" in captured.out
    assert "sweep 9.43 Hz, 1 mm, unsettled" in captured.err and "Traceback" not in captured.err


def test_an_error_that_could_not_be_estimated_is_said_so_not_printed_as_inf():
    """An unsettled case's estimate is inf (its resolution was never estimated): the summaries say
    'not estimated', and a batch's largest estimate is over its settled cases only."""
    from hdm_mj.record.summary import format_error_estimate, format_largest_error

    assert format_error_estimate(float("inf")) == "not estimated"
    assert format_error_estimate(2.5e-6) == "2.5e-06"
    assert format_largest_error([1e-6, float("inf"), 3e-6], [True, False, True]) == "largest estimated error of K* 3.0e-06"
    assert format_largest_error([float("inf")], [False]) == "no case settled: no error estimate"
