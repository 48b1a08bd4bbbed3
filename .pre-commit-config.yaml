# `pre-commit install` once (pip install -e .[test,dev]); then every commit runs what `make lint`
# runs. ruff is pinned to the test extra's version; mypy and clang-format are the ones installed
# by `bash tools/setup.sh --test` (mypy needs the package's own dependencies to see their types).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        entry: ruff check --force-exclude
        types_or: [python, pyi]
        files: ^(python|tests|bench)/
      - id: ruff-format
        name: ruff format
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        entry: ruff format --check --force-exclude
        types_or: [python, pyi]
        files: ^(python|tests|bench)/
      - id: mypy
        name: mypy (the package, as configured in pyproject.toml)
        language: system
        entry: mypy --config-file pyproject.toml
        pass_filenames: false
        files: ^python/hybridmap/.*\.pyi?$
      - id: clang-format
        name: clang-format
        language: system
        entry: clang-format --dry-run -Werror
        types_or: [c++]
        files: ^(cpp|tests/cpp|bench/cpp)/
