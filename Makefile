# Developer shortcuts. The two Quick-start commands of README.md are tools/setup.sh and tools/test.sh.
PY ?= python3

.PHONY: lint format stubs test bench

lint:            ## ruff (check + format), mypy on the package, clang-format on the C++
	ruff check python tests bench
	ruff format --check python tests bench
	mypy --config-file pyproject.toml
	clang-format --dry-run -Werror cpp/include/hybridmap/*.hpp cpp/src/*.cpp cpp/bindings/*.cpp cpp/bindings/*.hpp tests/cpp/*.cpp bench/cpp/*.cpp

format:          ## rewrite sources in the project's style
	ruff check --fix python tests bench
	ruff format python tests bench
	clang-format -i cpp/include/hybridmap/*.hpp cpp/src/*.cpp cpp/bindings/*.cpp cpp/bindings/*.hpp tests/cpp/*.cpp bench/cpp/*.cpp

stubs:           ## regenerate python/hybridmap/_core.pyi from the installed module
	$(PY) -m pybind11_stubgen hybridmap._core -o build/stubs && cp build/stubs/hybridmap/_core.pyi python/hybridmap/_core.pyi
	ruff check --fix -q python/hybridmap/_core.pyi; ruff format -q python/hybridmap/_core.pyi

test:
	bash tools/test.sh

bench:
	$(PY) bench/run_all.py
