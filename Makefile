# Thin wrapper over CMake. The two quick-start commands:
#   make demo   installs what building needs, builds the program, bakes scenes/default.json onto meshes/torus.ply
#   make test   installs the rest (test, benchmark and fuzzing tools), builds everything, runs the suite with ctest;
#               it prints the optional parts that were built (Python module, litbake::openmesh, the Mesa
#               conformance oracle, the viewer checks, fuzz replay) and fails if one is off although its
#               packages are installed (scripts/install-deps.sh check, cmake/LitbakeParts.cmake)
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps deps-demo build build-demo demo test bench clean

all: build

deps-demo:
	./scripts/install-deps.sh demo

deps:
	./scripts/install-deps.sh all

# The demo configures without the tests and benchmarks (their packages are
# `make test`'s); `make test` turns them on in the same build folder.
build-demo:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(JOBS) --target litbake_cli

# The check runs before the build, so that a part left out fails at once.
build:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DLITBAKE_BUILD_TESTS=ON -DLITBAKE_BUILD_BENCH=ON $(CMAKE_FLAGS)
	./scripts/install-deps.sh check $(BUILD)
	cmake --build $(BUILD) -j$(JOBS)

demo: deps-demo
	$(MAKE) build-demo
	mkdir -p out
	$(BUILD)/litbake bake meshes/torus.ply -o out/torus-lit.ply --scene scenes/default.json
	$(BUILD)/litbake bake meshes/torus.ply -o out/torus-lit.obj --scene scenes/default.json -q
	@echo "demo: wrote out/torus-lit.ply and out/torus-lit.obj (open them in MeshLab, Blender or CloudCompare)"

test: deps
	$(MAKE) build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)
	./scripts/install-deps.sh check $(BUILD)

bench: build
	$(BUILD)/bench/litbake_bench_kernel

clean:
	rm -rf $(BUILD) out
