# pre-commit (https://pre-commit.com): `pip install pre-commit && pre-commit install`.
# The same checks as .ci/run, with the versions pinned in pyproject.toml's [test] extra;
# local hooks run the installed tools, so the hook and CI cannot disagree.
repos:
  - repo: https://github.com/pre-commit/pre-commit-hooks
    rev: v5.0.0
    hooks:
      - id: check-yaml
      - id: check-toml
      - id: check-merge-conflict
      - id: check-added-large-files
        args: ["--maxkb=2000"]
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: mypy
        name: mypy (pyproject.toml)
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
