"""pyproject.toml: an editable, offline install into a virtual environment that sees Debian's numpy and h5py
(docs/python.md) imports the package from tools/python and installs the distributions command."""
import os
import subprocess
import sys
import tempfile
import unittest

PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class EditableInstall(unittest.TestCase):
    def test_pip_install_editable_offline(self):
        with tempfile.TemporaryDirectory() as d:
            venv = os.path.join(d, "venv")
            subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv], check=True)
            r = subprocess.run([os.path.join(venv, "bin", "pip"), "install", "--no-build-isolation", "--no-deps",
                                "--no-index", "--quiet", "-e", PACKAGE], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            r = subprocess.run([os.path.join(venv, "bin", "python"), "-c",
                                "import densus_analysis as da; print(da.__file__); print(da.boyer.mu(0.0))"],
                               capture_output=True, text=True, cwd=d)
            self.assertEqual(r.returncode, 0, r.stderr)
            path, mu = r.stdout.split()
            self.assertEqual(os.path.dirname(os.path.dirname(path)), PACKAGE)  # editable: the source itself
            self.assertEqual(float(mu), 0.32)
            self.assertTrue(os.access(os.path.join(venv, "bin", "densus-distributions"), os.X_OK))
        self.assertFalse([n for n in os.listdir(PACKAGE) if n.endswith(".egg-info")])  # nothing left in the tree


if __name__ == "__main__":
    unittest.main()
