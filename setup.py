"""Package discovery only; everything else is in pyproject.toml.

The core and every built-in plugin are found, not listed: a new folder in plugins/ with an
`__init__.py` is packaged as it is. `sites/` ships as the `pvt_sites` package (the example
sites `pvt sites` lists). pyproject.toml's `packages.find` cannot rename a folder, hence
this file.
"""

from setuptools import find_packages, setup

core = find_packages(include=["pvt_app", "pvt_app.*"])
plugins = find_packages("plugins", include=["pvt_*"])
setup(
    packages=[*core, *plugins, "pvt_sites"],
    package_dir={"pvt_sites": "sites", **{p: f"plugins/{p.replace('.', '/')}" for p in plugins}},
)
