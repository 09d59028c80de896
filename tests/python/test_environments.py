# SPDX-License-Identifier: Apache-2.0
"""Which interpreters import p4pcal: a venv made from the module's own interpreter with
--system-site-packages sees Debian's dist-packages, where the package installs it, and imports
it; an interpreter the compiled module was not built for gets an ImportError that says so."""
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig

import p4pcal

PACKAGE = pathlib.Path(p4pcal.__file__).parent


def test_a_venv_with_system_site_packages_sees_the_install_directory_and_imports(tmp_path):
    venv = tmp_path / "venv"
    # --without-pip: Debian ships ensurepip apart (python3-venv); the environment needs no pip here.
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    # The install directory (python/CMakeLists.txt: lib/python3/dist-packages under /usr) is on its path.
    done = subprocess.run([python, "-c", "import sys; print('/usr/lib/python3/dist-packages' in sys.path)"],
                          capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "True"
    # The venv's interpreter loads the compiled module as the installed one would (a copy of the
    # package on the venv's own site-packages, as a system directory would hold it).
    site = pathlib.Path(subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                       capture_output=True, text=True, check=True).stdout.strip())
    shutil.copytree(PACKAGE, site / "p4pcal")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([python, "-c", "import p4pcal; print(len(p4pcal.target('checkerboard:9x6:25')))"],
                          capture_output=True, text=True, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "54"


def test_another_interpreter_gets_a_clear_statement(tmp_path):
    # The compiled module carries its interpreter's ABI tag; another CPython finds no module of
    # its own tag. Renaming the tag makes this interpreter that other one.
    copy = tmp_path / "p4pcal"
    shutil.copytree(PACKAGE, copy)
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    for module in copy.glob("_p4pcal*" + suffix):
        module.rename(module.with_name("_p4pcal.cpython-399-x86_64-linux-gnu.so"))
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    done = subprocess.run([sys.executable, "-c", "import p4pcal"], capture_output=True, text=True, env=env,
                          cwd=tmp_path)
    assert done.returncode != 0
    message = done.stderr.strip().splitlines()[-1]
    assert message.startswith("ImportError: p4pcal's compiled module is built for CPython 3.")
    assert "/usr/bin/python3 -m venv --system-site-packages" in message and sys.executable in message
