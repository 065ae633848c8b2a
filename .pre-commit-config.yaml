# pre-commit (https://pre-commit.com): `pip install pre-commit && pre-commit install`.
# The hooks run the project's own ruff and mypy from .venv (the test extra installs them),
# so they check exactly what CI checks (.ci/run), and there are no hook repositories to fetch.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy -p cga
        entry: .venv/bin/mypy -p cga
        language: system
        types: [python]
        pass_filenames: false
      - id: layers
        name: the house in layers (tests/test_layers.py)
        entry: .venv/bin/python -m pytest -q -p no:cacheprovider tests/test_layers.py
        language: system
        types: [python]
        pass_filenames: false
