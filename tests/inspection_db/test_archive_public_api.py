"""The package exports exactly its public names, and every public module declares them."""

from __future__ import annotations

import importlib
import pkgutil

import inspection_db


def test_every_exported_name_exists_and_nothing_else_is_public():
    public = {name for name in dir(inspection_db) if not name.startswith("_")}
    modules = {info.name for info in pkgutil.iter_modules(inspection_db.__path__)}
    assert set(inspection_db.__all__) == public - modules
    assert len(inspection_db.__all__) == len(set(inspection_db.__all__))


def test_every_module_declares_all():
    for info in pkgutil.iter_modules(inspection_db.__path__):
        if info.ispkg:
            continue
        module = importlib.import_module(f"inspection_db.{info.name}")
        assert hasattr(module, "__all__"), info.name
        for name in module.__all__:
            assert hasattr(module, name), f"{info.name}.{name}"
