# Two commands on a fresh Debian 12 machine (as root; a bare one lacks make itself,
# so run `bash tools/bootstrap.sh` once first):
#   make run    installs what is missing, builds Release into build/, runs the main job
#   make test   the same set-up, then the whole default test suite
# SANITIZE=address,undefined builds into build-san/ with those sanitizers.
# NATIVE=ON builds for this CPU (-march=native); the default pins the instruction set,
# so results match the reference tables on every machine (README).
SANITIZE ?=
NATIVE ?= OFF
ifeq ($(SANITIZE),)
BUILD ?= build
BUILD_TYPE ?= Release
else
BUILD ?= build-san
BUILD_TYPE ?= RelWithDebInfo
endif
JOBS ?= $(shell nproc)
CTEST_ARGS ?=
OUT ?= out

.PHONY: all deps configure build run test test-full bench clean

all: build

deps:
	@bash tools/bootstrap.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DCTCR_SANITIZE=$(SANITIZE) -DCTCR_NATIVE=$(NATIVE) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	@bash tools/main_job.sh $(BUILD) $(OUT)

# Default suite: everything but the full-size `slow` regressions (their small
# versions run here).
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE slow $(CTEST_ARGS)

test-full: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# Every bench_* program; results in $(OUT)/bench/ (tools/run_benchmarks.sh).
bench: build
	@bash tools/run_benchmarks.sh $(BUILD) $(OUT)/bench

clean:
	rm -rf build build-san
