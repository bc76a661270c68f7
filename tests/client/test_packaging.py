"""client/pyproject.toml and its standard-library build backend: the wheel pip installs."""

import os
import sys
import tempfile
import unittest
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


if __name__ == "__main__":
    unittest.main()
