"""A 50-point sweep through Dask (examples/dask_sweep.py on a LocalCluster of two workers)
equals the CLI's `impactless sweep` rows bit for bit (issue 22 item 3)."""

import importlib.util
import pathlib

from dask.distributed import Client, LocalCluster

ROOT = pathlib.Path(__file__).resolve().parents[2]
VARY = ["gait.v0=0.4:0.6:5", "gait.force_program=paper,zmp-blend", "gait.s=0.22:0.34:5"]


def load_example():
    spec = importlib.util.spec_from_file_location("dask_sweep", ROOT / "examples" / "dask_sweep.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_dask_sweep_is_the_clis_bytes(run, tmp_path):
    config = tmp_path / "foot.toml"
    config.write_text("[gait]\nsteps = 3\n[foot]\nheel = 0.05\ntoe = 0.15\n")
    args = []
    for v in VARY:
        args += ["--vary", v]
    cli = tmp_path / "cli.csv"
    run("sweep", *args, "--config", config, "--tau-max", 60, "--out", cli)
    example = load_example()
    with Client(LocalCluster(n_workers=2, threads_per_worker=1, processes=True)) as client:
        # A small window of tasks in flight, so the reordering is exercised.
        lines = list(example.sweep_lines(client, VARY, str(config), 60.0, in_flight=7))
    text = "".join(lines)
    assert len(lines) == 1 + 50
    assert text == cli.read_text()
    # Not a sweep of nothing: valid and refused points both, the figures filled.
    assert ",true," in text and ",false," in text


def test_the_grid_covers_both_programs_unless_the_file_sets_one(tmp_path):
    # The CLI's rule (README "impactless sweep"): gait.force_program neither varied nor set in
    # the file is a last axis with both programs; set in the file, it is the file's alone.
    import impactless

    points = impactless.sweep_grid(["gait.v0=0.4,0.5"])
    assert [p["gait.force_program"] for p in points] == ["paper", "zmp-blend"] * 2
    assert impactless.sweep_header(["gait.v0=0.4,0.5"]).startswith("point,gait.v0,gait.force_program,")
    fixed = tmp_path / "fixed.toml"
    fixed.write_text('[gait]\nforce_program = "zmp-blend"\n')
    points = impactless.sweep_grid(["gait.v0=0.4,0.5"], config=str(fixed))
    assert points == [{"gait.v0": "0.4"}, {"gait.v0": "0.5"}]
