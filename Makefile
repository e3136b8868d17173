# Thin wrapper over CMake. The two quick-start commands:
#   make demo   installs what is missing, builds, bakes scenes/default.json onto meshes/torus.ply
#   make test   builds and runs the whole test suite with ctest
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps build demo test bench clean

all: build

deps:
	./scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

demo: deps
	$(MAKE) build
	mkdir -p out
	$(BUILD)/litbake bake meshes/torus.ply -o out/torus-lit.ply --scene scenes/default.json
	$(BUILD)/litbake bake meshes/torus.ply -o out/torus-lit.obj --scene scenes/default.json -q
	@echo "demo: wrote out/torus-lit.ply and out/torus-lit.obj (open them in MeshLab, Blender or CloudCompare)"

test: deps
	$(MAKE) build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

bench: build
	$(BUILD)/bench/litbake_bench_kernel

clean:
	rm -rf $(BUILD) out
