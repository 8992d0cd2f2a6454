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
# The library and the module compile as unity batches there too (SEAPKM_UNITY_BUILD): the
# instrumented build is the slow part, and the batches see the same code.
test-sanitize: $(VENV)/.deps
	cmake -S . -B build/sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAPKM_SANITIZE=ON -DSEAPKM_UNITY_BUILD=ON -DSEAPKM_BUILD_TESTS=ON \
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

# ---- fuzzing and the extended sanitizer runs (issue 11; docs/reliability.md, "Fuzzing", "Sanitizers") ----
# make fuzz: every harness FUZZ_TIME seconds (default 300), the C++ text readers under libFuzzer
# (clang, installed by tests/fuzz/install_clang.sh when missing) and the Python loaders under
# atheris; new inputs accumulate in build/fuzz/corpus/TARGET, findings in build/fuzz/crash-*.
# make fuzz-short (part of make test): the libFuzzer targets for FUZZ_SHORT_RUNS inputs each with
# a fixed seed, when clang is installed (else skipped: pytest's tests/python/test_fuzz_short.py
# runs every atheris harness, the C++ text readers included through the binding).
FUZZ_BUILD      ?= build/fuzz
FUZZ_TIME       ?= 300
FUZZ_SHORT_RUNS ?= 3000
FUZZ_CXX_TARGETS ?= text_model text_samples model_yaml
FUZZ_PY_TARGETS  ?= model_yaml trajectory_yaml samples_csv text_model text_samples
FUZZ_OPTS       = -timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1
.PHONY: fuzz fuzz-build fuzz-build-only fuzz-short test-sanitize-python test-sanitize-thread

fuzz-build: install
	@$(MAKE) --no-print-directory fuzz-build-only

fuzz-build-only:
	sh tests/fuzz/install_clang.sh
	CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAPKM_FUZZ=ON \
	      -DPython_EXECUTABLE=$(abspath $(PY)) > /dev/null
	cmake --build $(FUZZ_BUILD) -j$(JOBS)
	rm -rf $(FUZZ_BUILD)/seeds && $(PY) tests/fuzz/make_seeds.py $(FUZZ_BUILD)/seeds

fuzz: fuzz-build $(VENV)/.deps
	@for t in $(FUZZ_CXX_TARGETS); do \
	    echo "== libFuzzer fuzz_$$t, $(FUZZ_TIME) s"; mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	    SEAPKM_FUZZ_MODELS=$(FUZZ_BUILD)/seeds/text_model $(FUZZ_BUILD)/tests/fuzz/fuzz_$$t $(FUZZ_OPTS) \
	        -max_total_time=$(FUZZ_TIME) -artifact_prefix=$(FUZZ_BUILD)/ \
	        $(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/seeds/$$t || exit 1; \
	done
	@for t in $(FUZZ_PY_TARGETS); do \
	    echo "== atheris $$t, $(FUZZ_TIME) s"; mkdir -p $(FUZZ_BUILD)/corpus/py_$$t; \
	    SEAPKM_FUZZ_WORK=$(FUZZ_BUILD)/work $(PY) tests/fuzz/atheris_harness.py $$t $(FUZZ_OPTS) \
	        -max_total_time=$(FUZZ_TIME) -artifact_prefix=$(FUZZ_BUILD)/py_ \
	        $(FUZZ_BUILD)/corpus/py_$$t $(FUZZ_BUILD)/seeds/$$t || exit 1; \
	done

fuzz-short: install
	@if sh tests/fuzz/install_clang.sh --check; then \
	    $(MAKE) --no-print-directory fuzz-build-only || exit 1; \
	    for t in $(FUZZ_CXX_TARGETS); do \
	        echo "== libFuzzer fuzz_$$t: $(FUZZ_SHORT_RUNS) inputs, seed 1"; \
	        rm -rf $(FUZZ_BUILD)/short/$$t && mkdir -p $(FUZZ_BUILD)/short/$$t; \
	        SEAPKM_FUZZ_MODELS=$(FUZZ_BUILD)/seeds/text_model $(FUZZ_BUILD)/tests/fuzz/fuzz_$$t $(FUZZ_OPTS) \
	            -seed=1 -runs=$(FUZZ_SHORT_RUNS) -artifact_prefix=$(FUZZ_BUILD)/ \
	            $(FUZZ_BUILD)/short/$$t $(FUZZ_BUILD)/seeds/$$t > $(FUZZ_BUILD)/short/$$t.log 2>&1; \
	        rc=$$?; tail -n 12 $(FUZZ_BUILD)/short/$$t.log | grep -E "^(Done|stat::number_of_executed_units|==|SUMMARY)|fuzz finding"; \
	        [ $$rc -eq 0 ] || { tail -n 40 $(FUZZ_BUILD)/short/$$t.log; exit 1; }; \
	    done; \
	else \
	    echo "== fuzz-short: no clang with libFuzzer (make fuzz installs it); the text readers are fuzzed through the binding (tests/python/test_fuzz_short.py)"; \
	fi

# before pytest, whose summary stays the last line of make test
test-python: fuzz-short
# ---- end fuzzing ----

# ---- Python extension under ASan+UBSan, ThreadSanitizer (part of make test-sanitize) ----
# The extension is built by CMake (not pip) in the sanitizer build folders (build/sanitize, shared
# with the ctest run above, and build/tsan) and staged with the package's Python files in
# build/sanitize/site (build/tsan/site), which PYTHONPATH puts first. CPython is not instrumented:
# the sanitizer runtime is preloaded (LD_PRELOAD) and leak checking is off (CPython keeps its
# objects at exit). SANITIZE_PYTESTS: the binding, loader, hostile-input and fuzz-harness tests.
SANITIZE_PYTESTS ?= tests/python/test_pkm_api.py tests/python/test_chain_api.py tests/python/test_pkm_errors.py \
                    tests/python/test_batch_threads.py tests/python/test_hostile_inputs.py \
                    tests/python/test_loader_properties.py tests/python/test_samples_trajectory.py \
                    tests/python/test_general_pkm.py tests/python/test_fuzz_short.py
TSAN_PYTESTS     ?= tests/python/test_batch_threads.py
# (libstdc++ preloaded too: ASan's __cxa_throw interceptor must find it when it starts)
ASAN_ENV = LD_PRELOAD="$$($(CXX) -print-file-name=libasan.so) $$($(CXX) -print-file-name=libstdc++.so)" PYTHONPATH=$(abspath build/sanitize/site) \
           ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 SEAPKM_FUZZ_TIMEOUT=120
TSAN_ENV = LD_PRELOAD="$$($(CXX) -print-file-name=libtsan.so) $$($(CXX) -print-file-name=libstdc++.so)" PYTHONPATH=$(abspath build/tsan/site) \
           TSAN_OPTIONS=halt_on_error=1

# $(call stage_site,BUILD_DIR): the package's Python files, examples and the built _core in BUILD_DIR/site
define stage_site
	rm -rf $(1)/site && mkdir -p $(1)/site/seapkm/examples
	cp -r python/seapkm/. $(1)/site/seapkm/
	cp -r examples/models examples/trajectories examples/urdf $(1)/site/seapkm/examples/
	cp $(1)/_core*.so $(1)/site/seapkm/
endef

test-sanitize: test-sanitize-python test-sanitize-thread

test-sanitize-python: $(VENV)/.deps
	cmake -S . -B build/sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAPKM_SANITIZE=ON -DSEAPKM_UNITY_BUILD=ON -DSEAPKM_BUILD_TESTS=ON \
	      -DSEAPKM_BUILD_PYTHON=ON -DPython_EXECUTABLE=$(abspath $(PY)) > /dev/null
	cmake --build build/sanitize -j$(JOBS) --target _core
	$(call stage_site,build/sanitize)
	$(ASAN_ENV) $(PY) -c "import seapkm._core as c; assert '/build/sanitize/site/' in c.__file__, c.__file__"
	$(ASAN_ENV) $(PY) -m pytest -q -p no:cacheprovider $(SANITIZE_PYTESTS)

# ThreadSanitizer: the C++ control-loop tests (one model, a PkmData per thread) and the batch
# threads of the extension; any report fails the run (halt_on_error).
test-sanitize-thread: $(VENV)/.deps
	cmake -S . -B build/tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEAPKM_SANITIZE_THREAD=ON -DSEAPKM_UNITY_BUILD=ON -DSEAPKM_BUILD_TESTS=ON \
	      -DSEAPKM_BUILD_PYTHON=ON -DPython_EXECUTABLE=$(abspath $(PY)) > /dev/null
	cmake --build build/tsan -j$(JOBS) --target seapkm_control_loop_tests _core
	TSAN_OPTIONS=halt_on_error=1 build/tsan/seapkm_control_loop_tests
	$(call stage_site,build/tsan)
	$(TSAN_ENV) $(PY) -c "import seapkm._core as c; assert '/build/tsan/site/' in c.__file__, c.__file__"
	$(TSAN_ENV) $(PY) -m pytest -q -p no:cacheprovider $(TSAN_PYTESTS)
# ---- end Python extension under sanitizers ----
