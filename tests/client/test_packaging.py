"""client/pyproject.toml and its standard-library build backend: the wheel pip installs."""

import os
import subprocess
import sys
import tempfile
import unittest
import venv
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "client", "_build"))

import gmdem_build  # noqa: E402


class WheelTest(unittest.TestCase):
    def test_wheel_holds_the_package_and_the_console_command(self):
        with tempfile.TemporaryDirectory() as tmp:
            name = gmdem_build.build_wheel(tmp)
            self.assertEqual(name, "gmdem_client-0.1.0-py3-none-any.whl")
            with zipfile.ZipFile(os.path.join(tmp, name)) as z:
                names = set(z.namelist())
                self.assertIn("gmdem_client/cli.py", names)
                self.assertIn("gmdem_client/__main__.py", names)
                self.assertFalse([n for n in names if "__pycache__" in n or n.startswith("examples/")])
                info = "gmdem_client-0.1.0.dist-info/"
                self.assertIn("gmdem-client = gmdem_client.cli:main", z.read(info + "entry_points.txt").decode())
                meta = z.read(info + "METADATA").decode()
                # Standard library only: matplotlib is the one dependency, and only under the plots extra.
                requires = [line for line in meta.splitlines() if line.startswith("Requires-Dist:")]
                self.assertEqual(requires, ['Requires-Dist: matplotlib; extra == "plots"'])
                record = z.read(info + "RECORD").decode().splitlines()
                self.assertEqual(len(record), len(names))

    def test_version_matches_the_package(self):
        sys.path.insert(0, os.path.join(ROOT, "client"))
        import gmdem_client

        self.assertEqual(gmdem_build._project()["version"], gmdem_client.__version__)


class PipInstallTest(unittest.TestCase):
    """What a user types: pip install ./client in a fresh virtual environment, without the network."""

    def test_pip_install_gives_the_package_and_the_gmdem_client_command(self):
        with tempfile.TemporaryDirectory() as tmp:
            env_dir = os.path.join(tmp, "venv")
            try:
                venv.create(env_dir, with_pip=True)
            except Exception as e:  # Debian without python3-venv has no ensurepip
                self.skipTest(f"no venv with pip here ({e}); scripts/install-deps installs python3-venv")
            bin_dir = os.path.join(env_dir, "bin")
            pip = subprocess.run([os.path.join(bin_dir, "pip"), "install", "--no-index",
                                  "--disable-pip-version-check", "-q", os.path.join(ROOT, "client")],
                                 capture_output=True, text=True)
            self.assertEqual(pip.returncode, 0, pip.stdout + pip.stderr)
            env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
            cmd = subprocess.run([os.path.join(bin_dir, "gmdem-client"), "--help"], capture_output=True,
                                 text=True, env=env, cwd=tmp)
            self.assertEqual(cmd.returncode, 0, cmd.stderr)
            self.assertTrue(cmd.stdout.startswith("usage: gmdem-client"), cmd.stdout)
            where = subprocess.run([os.path.join(bin_dir, "python"), "-c",
                                    "import gmdem_client; print(gmdem_client.__file__)"],
                                   capture_output=True, text=True, env=env, cwd=tmp)
            self.assertEqual(where.returncode, 0, where.stderr)
            self.assertTrue(where.stdout.strip().startswith(env_dir), where.stdout)


if __name__ == "__main__":
    unittest.main()
