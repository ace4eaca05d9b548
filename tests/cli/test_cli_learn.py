import json

from cli_helpers import run


def test_dataset_build_verify_and_train(monkeypatch, capsys, tmp_path):
    data = tmp_path / "data"
    code, out, _ = run(monkeypatch, capsys, "dataset", "build", "--out", data, "--samples", 20, "--size", 16, "--seed", 3, "--jobs", 1)
    assert code == 0 and "20 samples (16 train, 4 test" in out
    code, out, _ = run(monkeypatch, capsys, "dataset", "verify", data)
    assert code == 0 and "OK, 20 samples" in out
    config = tmp_path / "tiny.toml"
    config.write_text('[model]\ngrid = 8\nbase_channels = 2\nattention_strides = [8]\n[train]\nepochs = 1\nbatch_size = 4\nthreads = 1\n')
    code, out, _ = run(monkeypatch, capsys, "train", "--data", data, "--config", config, "--out", tmp_path / "run")
    assert code == 0 and "epoch 1" in out and "connectivity" in out
    assert json.loads((tmp_path / "run" / "metrics.jsonl").read_text())["epoch"] == 1
    code, _, err = run(monkeypatch, capsys, "train", "--data", data, "--config", config, "--out", tmp_path / "run")
    assert code == 2 and "--resume" in err


def test_bad_dataset_and_config_are_one_line_errors(monkeypatch, capsys, tmp_path):
    code, _, err = run(monkeypatch, capsys, "dataset", "verify", tmp_path)
    assert code == 2 and "no manifest.json" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(monkeypatch, capsys, "dataset", "build", "--out", tmp_path / "d", "--samples", 0)
    assert code == 2 and "--samples" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("[train]\nepochs = 'many'\n[extra]\n")
    code, _, err = run(monkeypatch, capsys, "train", "--data", tmp_path, "--config", bad, "--out", tmp_path / "r")
    assert code == 2 and "unknown config section" in err
