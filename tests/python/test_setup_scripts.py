"""tests/system/apt_install.sh, which `make test` (chromium) and `make fuzz` (clang) use: it never
prompts for a password; without root it names the missing file and the command to run, exit 3."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "tests", "system", "apt_install.sh")


def test_present_file_means_nothing_to_do(tmp_path):
    run = subprocess.run(["sh", SCRIPT, "x", str(tmp_path), "no-such-package"], capture_output=True, text=True,
                         timeout=30)
    assert run.returncode == 0 and run.stdout == "" and run.stderr == ""


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("su") is None, reason="needs root to become another user")
def test_without_root_it_says_what_to_run_instead_of_prompting():
    with open(SCRIPT, "rb") as script:  # fed on stdin: nobody may not read pytest's folders
        run = subprocess.run(["su", "nobody", "-s", "/bin/sh", "-c",
                              "sh -s 'browser test' /nonexistent/chromium chromium"],
                             stdin=script, capture_output=True, timeout=30)
    stderr = run.stderr.decode()
    assert run.returncode == 3, stderr
    assert "/nonexistent/chromium is missing" in stderr and "sudo apt-get install chromium" in stderr
