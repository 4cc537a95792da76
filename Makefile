# The two set-up commands of README.md: `make demo` and `make test`. Both install what they need
# on first use (Debian packages, .venv/ with the package) and are quick when run again.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
APT_PACKAGES := g++ libpcl-dev libopenni2-dev libeigen3-dev libgtest-dev pkg-config clang-format clang libclang-rt-14-dev
SOURCES := $(shell git ls-files -co --exclude-standard cpp bindings python CMakeLists.txt pyproject.toml 2>/dev/null)
CPP_BUILD := build/cpp
CMAKE := $(VENV)/bin/cmake

.PHONY: demo test cpp-build test-cpp test-python test-no-openni2 check-format format stubs recording test-fuzz fuzz fuzz-build test-sanitize test-emulated test-properties soak deps install bench clean

demo: install
	$(VENV)/bin/layerscan demo --output demo.png

test: check-format test-cpp test-python test-no-openni2 test-fuzz

deps: $(VENV)/.deps
$(VENV)/.deps:
	@if ! dpkg -s $(APT_PACKAGES) >/dev/null 2>&1; then \
	  echo "installing Debian packages: $(APT_PACKAGES)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(APT_PACKAGES); \
	fi
	@python3 -c 'import venv, ensurepip, sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv python3-dev)
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q "scikit-build-core>=0.10" "pybind11>=3.0" cmake ninja pytest hypothesis matplotlib pillow pyyaml rosbags tqdm ray ruff pybind11-stubgen mypy atheris rerun-sdk
	$(VENV)/bin/pip install -q ros-rclpy ros-sensor-msgs ros-visualization-msgs ros-diagnostic-msgs ros-rmw-fastrtps-cpp
	touch $@

install: $(VENV)/.installed
$(VENV)/.installed: $(VENV)/.deps $(SOURCES)
	$(VENV)/bin/pip install -q --no-build-isolation .
	touch $@

# The C++ library, its tests and benchmarks (build/cpp).
cpp-build: $(VENV)/.deps
	mkdir -p build
	$(CMAKE) -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAYERSCAN_BUILD_TESTS=ON -DLAYERSCAN_WERROR=ON \
	  -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja -Wno-dev > $(CPP_BUILD).configure.log 2>&1 \
	  || (cat $(CPP_BUILD).configure.log; exit 1)
	$(CMAKE) --build $(CPP_BUILD)

test-cpp: cpp-build
	cd $(CPP_BUILD) && ../../$(VENV)/bin/ctest --output-on-failure --no-tests=error

test-python: install
	$(PY) -m pytest

# The bundled recording, from its one command (python/layerscan/data/recordings/README.md).
recording: install
	$(VENV)/bin/layerscan simulate paper_room --frames 5 --noise kinect --seed 0 \
	  --output python/layerscan/data/recordings/paper_room.oni

# Formatting: clang-format (.clang-format) for C++, ruff (pyproject.toml) for Python.
CXX_SOURCES = $(shell git ls-files 'cpp/*.cpp' 'cpp/*.hpp' 'bindings/*.cpp' 'bindings/*.hpp' 'tests/cpp/*.cpp' 'tests/cpp/*.hpp')
check-format: $(VENV)/.deps
	@clang-format --dry-run --Werror $(CXX_SOURCES) && echo "C++ formatting: clean"
	$(VENV)/bin/ruff format --check --quiet python tests docs
	$(VENV)/bin/ruff check --quiet python tests docs

format: $(VENV)/.deps
	clang-format -i $(CXX_SOURCES)
	$(VENV)/bin/ruff format --quiet python tests docs

# The type stubs of layerscan._core (python/layerscan/_core/*.pyi), from the built module.
stubs: install
	$(PY) tests/typing/make_stubs.py python

# The Python package built without OpenNI2 (-Ccmake.define.LAYERSCAN_WITH_OPENNI2=OFF).
test-no-openni2: $(VENV)/.deps
	rm -rf build/no-openni2-pkg
	$(VENV)/bin/pip install -q --no-build-isolation --no-deps --target build/no-openni2-pkg \
	  -Ccmake.define.LAYERSCAN_WITH_OPENNI2=OFF -Cbuild-dir=build/no-openni2 .
	PYTHONPATH=build/no-openni2-pkg $(PY) tests/build/check_without_openni2.py

# Fuzzing: libFuzzer harnesses of the C++ entry points (tests/fuzz/*.cpp, clang, ASan + UBSan)
# and atheris harnesses of the Python readers (tests/fuzz/fuzz_readers.py), each seeded with its
# committed corpus (tests/fuzz/corpus/<harness>: seeds and every crash found, replayed by
# tests/python/test_fuzz_corpus.py too). make test runs each for FUZZ_SECONDS; make fuzz longer.
FUZZ_SECONDS ?= 30
FUZZ_BUILD := build/fuzz
CXX_HARNESSES := fuzz_process_scan fuzz_process_points fuzz_config fuzz_pcd
PY_HARNESSES := carmen bag mcap image config
fuzz-build: $(VENV)/.deps
	CC=clang CXX=clang++ $(CMAKE) -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DLAYERSCAN_FUZZ=ON -DLAYERSCAN_WITH_OPENNI2=OFF -DLAYERSCAN_INSTALL_CPP=OFF \
	  -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja -Wno-dev > $(FUZZ_BUILD).configure.log 2>&1 \
	  || (cat $(FUZZ_BUILD).configure.log; exit 1)
	$(CMAKE) --build $(FUZZ_BUILD)

test-fuzz: fuzz-build install
	@set -e; for h in $(CXX_HARNESSES); do \
	  work=$$(mktemp -d); \
	  $(FUZZ_BUILD)/tests/fuzz/$$h -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/$$h- $$work tests/fuzz/corpus/$$h 2>$(FUZZ_BUILD)/$$h.log \
	    || { tail -40 $(FUZZ_BUILD)/$$h.log; exit 1; }; \
	  echo "$$h: $$(grep -o 'stat::number_of_executed_units: *[0-9]*' $(FUZZ_BUILD)/$$h.log | grep -o '[0-9]*$$') runs, no crash"; \
	  rm -rf $$work; done
	@set -e; for k in $(PY_HARNESSES); do \
	  work=$$(mktemp -d); \
	  $(PY) tests/fuzz/fuzz_readers.py $$k -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/py_$$k- $$work tests/fuzz/corpus/fuzz_readers_$$k 2>$(FUZZ_BUILD)/py_$$k.log \
	    || { grep -v Instrumenting $(FUZZ_BUILD)/py_$$k.log | tail -40; exit 1; }; \
	  echo "readers ($$k): $$(grep -o 'stat::number_of_executed_units: *[0-9]*' $(FUZZ_BUILD)/py_$$k.log | grep -o '[0-9]*$$') runs, no crash"; \
	  rm -rf $$work; done

fuzz:
	$(MAKE) test-fuzz FUZZ_SECONDS=300

# A longer hunt of the property tests (tests/python/test_properties.py), outside make test.
test-properties: install
	LAYERSCAN_PROPERTY_EXAMPLES=5000 $(PY) -m pytest -q tests/python/test_properties.py

# Long runs of the capture path (tests/soak/): 100,000 frames and 1,000 open/close cycles.
soak: install
	$(PY) tests/soak/soak_grabber.py

bench: install cpp-build
	$(PY) tests/bench/bench_table.py
	$(PY) tests/bench/carmen_scans.py build/real_scans.txt
	$(CPP_BUILD)/tests/bench/cpp/bench_baselines 40 build/real_scans.txt
	$(PY) tests/bench/bench_extractor.py

clean:
	rm -rf build $(VENV) demo.png

# The AVX2 and AVX-512 kernels in portable code (SIMDe, cpu_features.hpp), so that every vector
# level runs here whatever the processor has: the C++ suites at each level under AddressSanitizer
# and UndefinedBehaviorSanitizer (a full-width load past a buffer is caught, as SIMDe's masked
# loads read only their lanes), then the Python suite against that extension (its tests compare
# the levels in child processes).
EMU_BUILD := build/emulated
test-emulated: $(VENV)/.deps
	@dpkg -s libsimde-dev >/dev/null 2>&1 || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libsimde-dev)
	mkdir -p build
	$(CMAKE) -S . -B $(EMU_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLAYERSCAN_BUILD_TESTS=ON -DLAYERSCAN_WERROR=ON \
	  -DLAYERSCAN_SIMD_EMULATION=ON -DLAYERSCAN_SANITIZE=ON -DLAYERSCAN_INSTALL_CPP=OFF -DLAYERSCAN_WITH_OPENNI2=OFF \
	  -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja -Wno-dev > $(EMU_BUILD).configure.log 2>&1 \
	  || (cat $(EMU_BUILD).configure.log; exit 1)
	$(CMAKE) --build $(EMU_BUILD)
	cd $(EMU_BUILD) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  LSAN_OPTIONS=suppressions=$(abspath tests/cpp/lsan.supp) \
	  ../../$(VENV)/bin/ctest --output-on-failure --no-tests=error -E install_consumer
	rm -rf build/emulated-pkg
	$(VENV)/bin/pip install -q --no-build-isolation --no-deps --target build/emulated-pkg \
	  -Ccmake.define.LAYERSCAN_SIMD_EMULATION=ON -Cbuild-dir=build/emulated-ext .
	PYTHONPATH=$(abspath build/emulated-pkg) $(PY) -m pytest -q -p no:cacheprovider

# The C++ suite under AddressSanitizer and UndefinedBehaviorSanitizer.
test-sanitize: $(VENV)/.deps
	mkdir -p build
	$(CMAKE) -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLAYERSCAN_BUILD_TESTS=ON \
	  -DLAYERSCAN_SANITIZE=ON -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja -Wno-dev > build/sanitize.configure.log 2>&1 \
	  || (cat build/sanitize.configure.log; exit 1)
	$(CMAKE) --build build/sanitize
	cd build/sanitize && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  LSAN_OPTIONS=suppressions=$(abspath tests/cpp/lsan.supp) \
	  ../../$(VENV)/bin/ctest --output-on-failure --no-tests=error
	rm -rf build/asan-pkg
	$(VENV)/bin/pip install -q --no-build-isolation --no-deps --target build/asan-pkg \
	  -Ccmake.define.LAYERSCAN_SANITIZE=ON -Ccmake.build-type=RelWithDebInfo -Cbuild-dir=build/asan-ext .
	# The Python suite against that extension, the sanitizer runtimes preloaded (Python itself is
	# not instrumented: leak reports would be its own, so leak detection is off here).
	cd build && LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libubsan.so)" \
	  ASAN_OPTIONS=detect_leaks=0:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  PYTHONPATH=$(abspath build/asan-pkg) ../$(PY) -m pytest -q -p no:cacheprovider \
	  -c ../pyproject.toml --rootdir .. ../tests/python
