"""numba's disk cache is keyed by the whole package's source (solvers/__init__.py): numba itself
checks only the file defining a kernel, so a changed helper in another file (step/contact.py,
inlined into both kernels) must not load the kernels compiled before the change."""
import shutil
from pathlib import Path

import numba

import solvers


def test_the_kernels_cache_is_the_folder_of_this_source():
    assert numba.config.CACHE_DIR == solvers._kernel_cache_dir()
    assert Path(numba.config.CACHE_DIR).name.startswith("solvers-")


def test_a_change_in_any_file_of_the_package_moves_the_cache(tmp_path):
    tree = tmp_path / "solvers"
    shutil.copytree(Path(solvers.__file__).parent, tree, ignore=shutil.ignore_patterns("__pycache__"))
    before = solvers._kernel_cache_dir(tree)
    assert before == solvers._kernel_cache_dir(tree)                 # the same source, the same folder
    helper = tree / "step" / "contact.py"
    helper.write_text(helper.read_text() + "\n# a changed helper\n")
    assert solvers._kernel_cache_dir(tree) != before


def test_numba_cache_dir_is_honoured(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert Path(solvers._kernel_cache_dir()).parent == tmp_path
