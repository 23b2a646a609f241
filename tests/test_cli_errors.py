"""Every bad invocation is one line that names the flag, exit status 2, no traceback, and
nothing written: a table across all scenes and ``wsph study`` / ``bench`` / ``stress-test``.

Most rows run in this process (the checks come before any Warp kernel loads, so a row costs
milliseconds); a handful run the real command in a subprocess.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from wsph import cli

TAYLOR = "taylor_impact_rz"

#: (argv after "wsph", text the one error line must contain: the flag)
BAD = [
    # the ones listed in the issue
    (["run", "noh_1d", "--resolution", "0"], "--resolution"),
    (["run", "noh_1d", "--resolution", "-5"], "--resolution"),
    (["run", "noh_1d", "--resolution", "1"], "--resolution"),
    (["run", "noh_1d", "--radius", "0"], "--radius"),
    (["run", "noh_1d", "--geometry", "cubic"], "--geometry"),
    (["run", "noh_rz", "--resolution", "0"], "--resolution"),
    (["run", "noh_rz", "--jitter", "0.5"], "--jitter"),
    (["run", "sedov_1d", "--spacing", "0"], "--spacing"),
    (["run", TAYLOR, "--wall", "--rigid-wall"], "--rigid-wall"),
    (["run", "noh_1d", "--checkpoint-keep", "-1"], "--checkpoint-keep"),
    (["study", "noh_1d", "--resolutions", "0", "100"], "--resolutions"),
    (["run", TAYLOR, "--gap", "-1"], "--gap"),
    (["run", "noh_1d", "--snapshots", "5", "--t-end", "0.05"], "--snapshots"),
    (["run", "noh_1d", "--cadence", "0", "--t-end", "0.01"], "--cadence"),
    (["run", TAYLOR, "--speed", "0"], "--speed"),
    # noh_1d
    (["run", "noh_1d", "--resolution", "abc"], "--resolution"),
    (["run", "noh_1d", "--gamma", "1"], "--gamma"),
    (["run", "noh_1d", "--gamma", "nan"], "--gamma"),
    (["run", "noh_1d", "--cfl", "0"], "--cfl"),
    (["run", "noh_1d", "--cfl", "2"], "--cfl"),
    (["run", "noh_1d", "--c1", "-1"], "--c1"),
    (["run", "noh_1d", "--support", "0.5"], "--support"),
    (["run", "noh_1d", "--hoop-factor", "2"], "--hoop-factor"),
    (["run", "noh_1d", "--t-end", "0"], "--t-end"),
    (["run", "noh_1d", "--t-end", "inf"], "--t-end"),
    (["run", "noh_1d", "--snapshots", "-0.1"], "--snapshots"),
    (["run", "noh_1d", "--checkpoint-every", "0"], "--checkpoint-every"),
    (["run", "noh_1d", "--restart", "no_such_state.h5"], "--restart"),
    (["run", "noh_1d", "--no-such-flag"], "--no-such-flag"),
    # sedov_1d
    (["run", "sedov_1d", "--geometry", "cubic"], "--geometry"),
    (["run", "sedov_1d", "--gamma", "0.9"], "--gamma"),
    (["run", "sedov_1d", "--hot-radius", "200"], "--hot-radius"),
    (["run", "sedov_1d", "--resolution", "2"], "--resolution"),
    (["run", "sedov_1d", "--spacing", "200"], "--spacing"),
    (["run", "sedov_1d", "--background-energy", "-1"], "--background-energy"),
    # the multi-dimensional gas scenes
    (["run", "noh_2d", "--resolution", "1"], "--resolution"),
    (["run", "noh_3d", "--size", "0"], "--size"),
    (["run", "noh_rz", "--momentum", "sideways"], "--momentum"),
    (["run", "noh_rz", "--transverse-factor", "3"], "--transverse-factor"),
    (["run", "noh_rz", "--hourglass", "-0.1"], "--hourglass"),
    (["run", "noh_rz", "--density-update", "magic"], "--density-update"),
    (["run", "sedov_2d", "--resolution", "2"], "--resolution"),
    (["run", "sedov_2d", "--jitter", "0.3"], "--jitter"),
    (["run", "elastic_bars", "--speed", "0"], "--speed"),
    (["run", "elastic_bars", "--periods", "0"], "--periods"),
    # taylor
    (["run", TAYLOR, "--spacing", "0.07"], "--spacing"),
    (["run", TAYLOR, "--resolution", "1"], "--resolution"),
    (["run", TAYLOR, "--strength", "steel"], "--strength"),
    (["run", TAYLOR, "--switch-floor", "1.5"], "--switch-floor"),
    (["run", TAYLOR, "--taylor-quinney", "-0.1"], "--taylor-quinney"),
    (["run", TAYLOR, "--gap", "0.1", "--wall"], "--gap"),
    # commands
    (["run", "no_such_scene"], "scene"),
    (["study", "noh_1d", "--resolutions", "2", "100"], "--resolution"),
    (["study", TAYLOR, "--resolutions", "1", "5"], "--resolution"),
    (["bench", "--sizes", "3"], "sizes"),
    (["bench", "--steps", "0"], "steps"),
    (["bench", "--warmup", "-1"], "warmup"),
    (["stress-test", "--cases", "no_such_case"], "--cases"),
]


def _error_lines(text: str) -> list[str]:
    # Warp prints one warning of its own on a machine without a CUDA driver: not ours
    return [line for line in text.splitlines() if line.strip() and not line.startswith("Warp CUDA warning")]


def _with_output(argv, folder):
    if "--output" in argv:
        return list(argv)
    return list(argv) + ["--output", str(folder)]


def _snapshot(folder):
    return {name: (folder / name).read_bytes() for name in sorted(os.listdir(folder))}


@pytest.fixture
def earlier_output(tmp_path):
    """A folder holding the output of an earlier run; a bad invocation must leave it alone."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "noh_1d.h5").write_bytes(b"an earlier state")
    (out / "noh_1d.json").write_text("{}")
    return out


def test_the_table_is_long_enough():
    assert len(BAD) >= 40
    scenes = {argv[1] for argv, _ in BAD if argv[0] in ("run", "study")}
    assert scenes >= {"noh_1d", "noh_2d", "noh_3d", "noh_rz", "sedov_1d", "sedov_2d", "elastic_bars", TAYLOR}
    assert {argv[0] for argv, _ in BAD} >= {"run", "study", "bench", "stress-test"}


@pytest.mark.parametrize("flags,flag", [(["--t-end", "-1"], "--t-end"), (["--cadence", "0"], "--cadence")])
def test_every_scene_checks_the_common_flags(flags, flag, earlier_output, capsys):
    """Whatever scenes there are (new ones too): the common flags are checked the same way."""
    from wsph import scenes_available

    for name in scenes_available():
        try:
            code = cli.main(["run", name, "--output", str(earlier_output)] + flags)
        except SystemExit as exc:
            code = exc.code
        lines = _error_lines(capsys.readouterr().err)
        assert code == 2 and len(lines) == 1 and flag in lines[0], (name, lines)


@pytest.mark.parametrize("argv,flag", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_invocation_is_one_line_naming_the_flag(argv, flag, earlier_output, capsys):
    before = _snapshot(earlier_output)
    try:
        code = cli.main(_with_output(argv, earlier_output))
    except SystemExit as exc:
        code = exc.code
    captured = capsys.readouterr()
    lines = _error_lines(captured.err)
    assert code == 2, captured
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ") and flag in lines[0], lines[0]
    assert "Traceback" not in captured.err + captured.out
    assert _snapshot(earlier_output) == before


def test_output_that_is_a_file_or_not_writable(tmp_path, capsys):
    a_file = tmp_path / "README.md"
    a_file.write_text("not a folder")
    for output in (str(a_file), str(a_file / "below")):
        code = cli.main(["run", "noh_1d", "--resolution", "20", "--t-end", "0.01", "--output", output])
        lines = _error_lines(capsys.readouterr().err)
        assert code == 2 and len(lines) == 1 and "--output" in lines[0], lines
    assert a_file.read_text() == "not a folder"


def test_the_python_api_checks_the_same_declarations():
    from wsph.params import UsageError
    from wsph.runner import arguments
    from wsph.scenes import noh_1d, taylor_impact_rz

    args = arguments(noh_1d, resolution=50, t_end=0.1)
    assert args.resolution == 50 and args.cfl == 0.5
    with pytest.raises(UsageError, match=r"^--resolution: expected an integer >= 3, got 0"):
        arguments(noh_1d, resolution=0)
    with pytest.raises(UsageError, match=r"^--geometry: invalid choice 'cubic'"):
        arguments(noh_1d, geometry="cubic")
    with pytest.raises(UsageError, match=r"^--rigid-wall: not allowed together with --wall"):
        arguments(taylor_impact_rz, wall=True, rigid_wall=True)
    with pytest.raises(UsageError, match=r"^--gap"):
        arguments(taylor_impact_rz, gap=-1.0)
    with pytest.raises(UsageError, match=r"^--snapshots"):
        arguments(noh_1d, snapshots=[5.0], t_end=0.05)
    with pytest.raises(UsageError, match=r"^--no-such: no such flag"):
        arguments(noh_1d, no_such=1)


def test_cadence_zero_is_rejected_by_the_simulation_too():
    from wsph.runner import arguments
    from wsph.scenes import noh_1d
    from wsph.simulation import Simulation

    with pytest.raises(ValueError, match=r"^cadence: expected an integer >= 1"):
        Simulation(noh_1d.build(arguments(noh_1d, resolution=10)), device="cpu", cadence=0)


def test_run_help_lists_the_scenes_and_the_common_flags(capsys):
    from wsph import scenes_available

    for flag in ("--help", "-h"):
        assert cli.main(["run", flag]) == 0
        out = capsys.readouterr().out
        assert all(name in out for name in scenes_available())
        assert "--t-end" in out and "--restart" in out and "--dry-run" in out


SUBPROCESS = [(["run", TAYLOR, "--gap", "-1"], "--gap"),
              (["run", TAYLOR, "--wall", "--rigid-wall"], "--rigid-wall"),
              (["study", "noh_1d", "--resolutions", "0", "100"], "--resolutions"),
              (["run", "noh_1d", "--snapshots", "5", "--t-end", "0.05"], "--snapshots")]


@pytest.mark.parametrize("argv,flag", SUBPROCESS, ids=[" ".join(a) for a, _ in SUBPROCESS])
def test_bad_invocation_in_a_subprocess(argv, flag, earlier_output):
    before = _snapshot(earlier_output)
    done = subprocess.run([sys.executable, "-m", "wsph.cli"] + _with_output(argv, earlier_output),
                          capture_output=True, text=True, timeout=120)
    lines = _error_lines(done.stderr)
    assert done.returncode == 2, done
    assert len(lines) == 1 and flag in lines[0], lines
    assert "Traceback" not in done.stderr and _snapshot(earlier_output) == before


def test_debug_shows_the_traceback(capsys):
    assert cli.main(["run", "noh_1d", "--resolution", "20", "--t-end", "0.01", "--restart", "missing.h5",
                     "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1].startswith("error: --restart")
