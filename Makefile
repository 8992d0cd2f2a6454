# seapkm: `make demo` runs the torso example end to end, `make test` builds and runs all tests.
# Everything goes into an isolated virtual environment (.venv) made from the system python3.

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
CPP_BUILD := build/cpp
JOBS   ?= 2

.PHONY: all install cpp test test-cpp test-python test-sanitize demo bench clean

all: install

# build and runtime packages (requirements.txt): all that `make demo` needs
$(VENV)/.base: requirements.txt
	@echo "== setting up $(VENV): build and runtime packages (requirements.txt; first time about a minute)"
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.txt
	touch $@

# plus the test and benchmark references (requirements-dev.txt: Pinocchio, MuJoCo, Playwright, ...)
$(VENV)/.deps: $(VENV)/.base requirements-dev.txt
	@echo "== installing the test references into $(VENV) (requirements-dev.txt; first time a few minutes)"
	$(PY) -m pip install -q -r requirements-dev.txt
	touch $@

# the Python package (C++ core built by scikit-build-core, incremental in build/)
install: $(VENV)/.base
	@echo "== building and installing seapkm into $(VENV) (C++ core, Release; first time about a minute)"
	$(PY) -m pip install -q --no-build-isolation .

# the C++ library and its GoogleTest suite
cpp: $(VENV)/.deps
	cmake -S . -B $(CPP_BUILD) -DCMAKE_BUILD_TYPE=Release -DSEAPKM_BUILD_TESTS=ON \
	      -DPython_EXECUTABLE=$(abspath $(PY)) > /dev/null
	cmake --build $(CPP_BUILD) -j$(JOBS)

test-cpp: cpp
	cd $(CPP_BUILD) && ctest --output-on-failure -j$(JOBS)

# the report test opens report.html in Debian's chromium (installed here when missing)
test-python: install $(VENV)/.deps
	sh tests/browser/install_browser.sh
	$(PY) -m pytest -q

test: test-cpp test-python

# the C++ library and tests under AddressSanitizer + UndefinedBehaviorSanitizer (-O2 -g); any
# report fails the run. The allocation-probe tests are not built there (they replace malloc).
test-sanitize: $(VENV)/.deps
	cmake -S . -B build/sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAPKM_SANITIZE=ON -DSEAPKM_BUILD_TESTS=ON \
	      -DPython_EXECUTABLE=$(abspath $(PY)) > /dev/null
	cmake --build build/sanitize -j$(JOBS)
	cd build/sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	    ctest --output-on-failure -j$(JOBS)

demo: install
	$(VENV)/bin/seapkm demo

bench: install $(VENV)/.deps
	$(PY) benchmarks/run.py

clean:
	rm -rf build out
