"""No silent wrong numbers from the rig: every bad argument of its API and of its commands is
refused with the argument and the value named, and a case that did not settle is marked wherever
its number goes.

Checklist: API -> ParameterError naming the argument and the value; CLI -> exit 2, the option and
the value in one message, no traceback; a result with an unsettled case -> the CSV's ``settled``
column 0, a warning line, exit 3 after the files are written.
"""

import math

import numpy as np
import pytest

from hdm_mj.cli import main
from hdm_mj.errors import ParameterError
from hdm_mj.rig import dynamic_test, static_test, sweep

NAN, INF = math.nan, math.inf

API_CASES = [
    # (call, words the message must hold)
    (lambda m: static_test(m, amplitude_m=0.0), ["amplitude_m", "0 mm", "> 0"]),
    (lambda m: static_test(m, amplitude_m=-3e-3), ["amplitude_m", "-3 mm"]),
    (lambda m: static_test(m, amplitude_m=NAN), ["amplitude_m", "nan"]),
    (lambda m: static_test(m, amplitude_m=INF), ["amplitude_m", "inf"]),
    (lambda m: static_test(m, amplitude_m=[1e-3, 2e-3]), ["amplitude_m", "one number"]),
    (lambda m: static_test(m, amplitude_m="3 mm"), ["amplitude_m", "'3 mm'"]),
    (lambda m: static_test(m, amplitude_m=9e-3), ["static test", "0.000 to 18.000 mm", "rubber static curve"]),
    (lambda m: static_test(m, samples=2), ["samples", "2", "integer >= 3"]),
    (lambda m: static_test(m, samples=100.5), ["samples", "100.5"]),
    (lambda m: static_test(m, rtol=0.0), ["rtol", "0.0"]),
    (lambda m: sweep(m, [0.0], [1e-3], [800.0]), ["freq_hz", "0 Hz"]),
    (lambda m: sweep(m, [-5.0], [1e-3], [800.0]), ["freq_hz", "-5 Hz"]),
    (lambda m: sweep(m, [NAN], [1e-3], [800.0]), ["freq_hz", "nan"]),
    (lambda m: sweep(m, [INF], [1e-3], [800.0]), ["freq_hz", "inf"]),
    (lambda m: sweep(m, [], [1e-3], [800.0]), ["freq_hz", "non-empty"]),
    (lambda m: sweep(m, ["ten"], [1e-3], [800.0]), ["freq_hz", "'ten'"]),
    (lambda m: sweep(m, [10.0], [0.0], [800.0]), ["amp_m", "0 mm"]),
    (lambda m: sweep(m, [10.0], [-1e-3], [800.0]), ["amp_m", "-1 mm"]),
    (lambda m: sweep(m, [10.0], [1e-3], [-1.0]), ["preload_n", "-1 N"]),
    (lambda m: sweep(m, [10.0], [1e-3], [NAN]), ["preload_n", "nan"]),
    (lambda m: sweep(m, [10.0], [1e-3], [5000.0]), ["preload", "5000"]),
    (lambda m: sweep(m, [10.0], [6e-3], [800.0]), ["leaves the rubber static curve"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], method="fem"), ["method", "'fem'", "'time', 'linear'"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol=0.0), ["rtol", "0.0", "from 1e-10"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol=1e-15), ["rtol", "1e-15", "from 1e-10"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol=-1e-6), ["rtol", "-1e-06"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol=0.5), ["rtol", "0.5", "to 0.01"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol=NAN), ["rtol", "nan"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol="1e-5"), ["rtol", "'1e-5'"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], rtol=True), ["rtol", "True"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], workers=0), ["workers", "0"]),
    (lambda m: sweep(m, [10.0], [1e-3], [800.0], workers=1.5), ["workers", "1.5"]),
    (lambda m: dynamic_test(m, [5.0, 10.0], 1e-3, 800.0), ["one frequency", "2 cases"]),
    (lambda m: dynamic_test(m, 10.0, 1e-3, 800.0, cycles_shown=0), ["cycles_shown", "0"]),
    (lambda m: dynamic_test(m, 10.0, 1e-3, 800.0, samples_per_cycle=2), ["samples_per_cycle", "2"]),
    (lambda m: dynamic_test(m, 0.0, 1e-3, 800.0), ["freq_hz", "0 Hz"]),
]


@pytest.mark.parametrize("call, words", API_CASES, ids=[f"api{i}" for i in range(len(API_CASES))])
def test_bad_api_arguments_raise_a_parameter_error_naming_argument_and_value(wang, call, words):
    with pytest.raises(ParameterError) as err:
        call(wang)
    for w in words:
        assert w in str(err.value)


CLI_CASES = [
    (["static", "wang2005", "--amp", "9"], "leaves the rubber static curve"),
    (["harmonic", "wang2005", "--freq", "-1"], "--freq '-1'"),
    (["harmonic", "wang2005", "--freq", "10", "--preload", "5000"], "5000"),
    (["harmonic", "wang2005", "--freq", "10", "--amp", "7"], "leaves the rubber static curve"),
    (["harmonic", "wang2005", "--freq", "10", "--rtol", "0"], "--rtol '0'"),
    (["harmonic", "wang2005", "--freq", "10", "--rtol", "0.5"], "--rtol '0.5'"),
    (["harmonic", "wang2005", "--freq", "10", "--rtol", "abc"], "--rtol 'abc'"),
    (["sweep", "wang2005", "--rtol", "0"], "--rtol '0'"),
    (["sweep", "wang2005", "--rtol=-1e-6"], "--rtol '-1e-6'"),
    (["sweep", "wang2005", "--rtol", "nan"], "--rtol 'nan'"),
    (["sweep", "wang2005", "--rtol", "1"], "--rtol '1'"),
    (["sweep", "wang2005", "--workers", "0"], "--workers '0'"),
    (["sweep", "wang2005", "--workers", "1.5"], "--workers '1.5'"),
    (["sweep", "wang2005", "--workers", "two"], "--workers 'two'"),
    (["sweep", "wang2005", "--method", "fem"], "'fem'"),
    (["sweep", "wang2005", "--freq", "10:1:5"], "--freq '10:1:5'"),
    (["sweep", "wang2005", "--amp", "0"], "--amp '0'"),
    (["sweep", "wang2005", "--amp", "6"], "leaves the rubber static curve"),
    (["sweep", "wang2005", "--preload", "5000"], "5000"),
]


@pytest.mark.parametrize("argv, message", CLI_CASES, ids=[" ".join(a) for a, _ in CLI_CASES])
def test_bad_rig_command_values_exit_2_naming_option_and_value(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_an_unsettled_case_is_marked_in_the_csv_warned_and_exits_3(tmp_path, capsys, monkeypatch, lumped_path):
    import hdm_mj.rig as rig
    from hdm_mj.rig.lanes import UNSETTLED

    real = rig.sweep

    def one_unsettled(*args, **kw):
        res = real(*args, **kw)
        res.status[1] = UNSETTLED
        return res

    monkeypatch.setattr(rig, "sweep", one_unsettled)
    rc = main(["sweep", lumped_path, "--freq", "5,50", "--amp", "1", "--out", str(tmp_path), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 3
    assert "warning: 1 of 2 cases unsettled" in err and "1 of 2 cases did not settle" in err
    assert "Traceback" not in err
    rows = np.genfromtxt(tmp_path / "sweep.csv", delimiter=",", names=True)
    assert list(rows["settled"]) == [1.0, 0.0]


def test_extrapolated_frequencies_are_marked_and_warned(capsys, wang, lumped_model):
    """The default mount's rubber data span its dynamic table's frequencies; 300 Hz lies beyond.
    A lumped mount has no identified data to leave."""
    table = wang.params.dynamic_table["frequency"]
    res = sweep(wang, [float(np.max(table)) * 3], [1e-4], [800.0], method="linear")
    assert res.extrapolated.all()
    assert "outside the rubber's identified dynamic data" in res.problems()[0]
    assert not sweep(lumped_model, [1000.0], [1e-4], [800.0], method="linear").extrapolated.any()


@pytest.mark.parametrize("freq, amp, preload", [
    (np.geomspace(1, 100, 7), [1e-4, 2e-4, 1e-3], [0.0, 800.0]),
    (5.0, 1e-3, 800.0),
    ([1.0, 2.0], [1e-3], [1.0, 2.0, 3.0]),
])
def test_harmonic_cases_are_the_grid_frequency_slowest_preload_fastest(freq, amp, preload):
    """The flat case arrays are np.meshgrid(..., indexing="ij") raveled (an independent spelling
    of the same grid): the sweep's results and CSV rows are in that order."""
    from hdm_mj.rig.checks import harmonic_cases

    grid = np.meshgrid(np.atleast_1d(freq), np.atleast_1d(amp), np.atleast_1d(preload), indexing="ij")
    for expected, got in zip(grid, harmonic_cases(freq, amp, preload)):
        assert np.array_equal(expected.ravel(), got)


def test_a_tight_rtol_that_needs_too_many_steps_is_named_as_the_cause():
    """Where the step budget is exceeded only because rtol is tighter than the default, the refusal
    names rtol first (the user's choice) and says a larger one helps; on a59f36f it named only the
    frequency. Reference: the same case at the default rtol is planned without refusal."""
    import numpy as np

    from hdm_mj.mount import load_model
    from hdm_mj.rig.harmonic import harmonic_batch
    from hdm_mj.rig.plan import DEFAULT_RTOL

    m = load_model("wang2005")
    F, A, P = np.array([10.0]), np.array([1e-4]), np.array([800.0])
    harmonic_batch(m, F, A, P, rtol=DEFAULT_RTOL)
    with pytest.raises(ParameterError, match=r"rtol = 1e-10 \(--rtol\): at freq_hz = 10 Hz .*give a larger rtol"):
        from hdm_mj.rig import checks

        checks.check_work(F, np.array([524288]), np.array([40]), rtol=1e-10)


@pytest.mark.parametrize("freq", [1e-5, 1e-9])
def test_a_frequency_too_slow_for_the_rig_is_refused_by_name_without_raw_warnings(freq):
    """A frequency so low that no RK4 step count keeps a period stable on the mount's fastest pole
    is a ParameterError naming freq_hz and pointing to the static test, raised before planning and
    with no numpy RuntimeWarning; on a59f36f it was a ComputationError "plan ... is not finite"
    after thousands of overflow warnings. Reference: the stability count itself (plan._stable_steps,
    the kernel's own rule), which at 1e-3 Hz is still a plan that runs."""
    import warnings

    from hdm_mj.mount import load_model
    from hdm_mj.rig import dynamic_test

    m = load_model("wang2005")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ParameterError, match=rf"freq_hz = {freq:g} Hz: too slow for the time-domain rig.*static"):
            dynamic_test(m, freq, 1e-3, 800.0)
