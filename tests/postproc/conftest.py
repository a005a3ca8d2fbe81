"""pytest set-up: postproc is imported from the repository root; synthetic runs are built once
per test session in a temporary folder."""

import os
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.dirname(__file__))

import synthetic  # noqa: E402


@pytest.fixture(scope="session")
def inversion_run(tmp_path_factory):
    run_dir = str(tmp_path_factory.mktemp("inversion-run"))
    info = synthetic.inversion_run(run_dir)
    info["dir"] = run_dir
    return info
