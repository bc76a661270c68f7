"""check_docs.py finds what it promises to find, on a small made-up repository (ctest docs_checker)."""

import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

CHECKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_docs.py")


def run_checker(files):
    with tempfile.TemporaryDirectory() as root:
        for name, text in files.items():
            os.makedirs(os.path.dirname(os.path.join(root, name)), exist_ok=True)
            with open(os.path.join(root, name), "w", encoding="utf-8") as f:
                f.write(textwrap.dedent(text))
        p = subprocess.run([sys.executable, CHECKER, "--root", root], capture_output=True, text=True)
        return p.returncode, p.stdout


BASE = {
    "Makefile": "build:\n\ttrue\ntest: build\n\ttrue\n",
    "docs/page.md": "# A page\n\n## Second part\n\ntext\n",
    "engine/core/thing.hpp": "",
}


class CheckDocsTest(unittest.TestCase):
    def test_a_clean_readme_passes(self):
        rc, out = run_checker(BASE | {"README.md": """\
            # Project

            See [the page](docs/page.md#second-part) and `engine/core/thing.hpp`, `engine/core/KIND.hpp`.

            ```sh
            make build && make test   # comment
            ```

            ```python
            print("ok")
            ```
            """})
        self.assertEqual(rc, 0, out)

    def test_each_kind_of_failure_is_reported(self):
        rc, out = run_checker(BASE | {"README.md": """\
            # Project

            [gone](docs/gone.md) [no heading](docs/page.md#third-part) [outside](../elsewhere.md)
            and `engine/core/missing.hpp`.

            ```sh
            make nothing
            if then (
            ```

            ```python
            def (:
            ```
            """})
        self.assertEqual(rc, 1, out)
        for expected in ("link docs/gone.md: no such file", "no heading #third-part",
                         "link ../elsewhere.md leaves the repository",
                         "path engine/core/missing.hpp: no such file", "make nothing: no such target",
                         "sh block does not parse", "python block does not parse"):
            self.assertIn(expected, out)


if __name__ == "__main__":
    unittest.main()
