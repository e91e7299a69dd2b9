# For those who use pre-commit (https://pre-commit.com): `pre-commit install` once, then every commit runs
# the lint of `make lint` with the ruff pinned in requirements.txt (from .venv, so no download).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check (make lint)
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
