# HKD-MPC toolchain. `make` builds the C libraries from the committed generated/ code (no Python needed);
# `make demo` and `make test` also create the Python environment on first use.
#
#   make [ROBOT=a1]            build build/<robot>/lib<robot>_hkd.{a,so} and build/libhkd_runtime.a
#   make generate [ROBOT=a1]   regenerate generated/<robot>/ from robots/<robot>/robot.toml
#   make check-generated       regenerate into a temporary folder and fail on any difference
#   make test                  set up, build, and run every test (what CI runs)
#   make demo                  set up, build, run A1's leap in MuJoCo (metrics, plots, MP4 in build/demo/)
#   make bench                 speed of the generated functions, hand vs generated Q assembly, then MPC replans
#                              vs CasADi + fatrop / ipopt, the convex MPC's QP time beside the HKD replan, and the
#                              closed loop's speed in Python, in C pieces, in one C step and in C alone
#   make test-c / test-asan    C tests of the runtime, plain / with AddressSanitizer + UBSan (part of make test)
#   make test-tsan             the two-thread mode under ThreadSanitizer (part of make test)
#   make fuzz [FUZZ_SEED=1 FUZZ_INPUTS=20000]   random inputs and call sequences through the C API under ASan +
#                              UBSan (A1 model); make test runs a short one
#   make example               install into build/install, build examples/stand_replan.c against it, run it
#   make example-mujoco        the whole controller in C on MuJoCo's C API (examples/mujoco_c), A1 and Mini Cheetah
#   make install PREFIX=/usr/local   headers into PREFIX/include/hkd, libraries into PREFIX/lib
#   make sim-suite             every motion on both robots in MuJoCo, summary in build/sim/suite.json
#   make compare               HKD-MPC against the convex MPC baseline, side by side (build/compare/compare.md)
#   make campaign              campaigns/robustness.toml on 2 worker processes, report in build/campaigns/robustness/
#   make jump-grid             every jump with one target changed at a time, A1 and Mini Cheetah (build/jump_grid/)

.DEFAULT_GOAL := all
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

ROBOTS := $(patsubst robots/%/robot.toml,%,$(wildcard robots/*/robot.toml))
ROBOT ?= $(ROBOTS)

CC ?= gcc
# -ffp-contract=fast: -std=c99 turns off the fused multiply-adds that GNU C mode allows by default; the kernels are
# FMA chains. -march=native: the libraries are built on and for the machine that runs the controller.
OPT ?= -O2 -march=native -ffp-contract=fast
# The q_function_<mode> kernels (templates/q_function.c.mako) are loops over fixed sparsity patterns; -O3's
# vectoriser turns all of them into vector code, -O2's cheap cost model about a third (1.34 -> 0.90 us per call in a
# sweep, a trot mode). The rest of OPT applies to them too.
KERNEL_OPT ?= -O3 $(filter-out -O%,$(OPT))
# -fno-semantic-interposition: calls inside one generated file (CasADi's casadi_sq, ...) stay direct in the shared
# library instead of going through its PLT.
GEN_PIC := -fPIC -fno-semantic-interposition
# Hand-written and template-rendered C: strict. CasADi output: its unused iw/w/mem arguments are expected.
TOOLS_CFLAGS := -std=c99 -O2 -Wall -Wextra -Werror -pedantic
STRICT_CFLAGS := -std=c99 $(OPT) -fPIC -Wall -Wextra -Werror -pedantic
GEN_CFLAGS := -std=c99 $(OPT) $(GEN_PIC) -Wall -Wextra -Werror -Wno-unused-parameter
KERNEL_CFLAGS := -std=c99 $(KERNEL_OPT) $(GEN_PIC) -Wall -Wextra -Werror -pedantic
INCLUDES := -Igenerated
ASAN_CFLAGS := -std=c99 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all \
  -Wall -Wextra -Wno-unused-parameter
# The HS-DDP runtime (hand-written, robot-agnostic) is linked into every robot's library.
RT_OPT ?= -O3 -march=native -ffp-contract=fast
RT_CFLAGS := -std=c99 $(RT_OPT) -fPIC -fvisibility=hidden -Wall -Wextra -Werror -pedantic -Wshadow -Wstrict-prototypes
RT_INCLUDES := -Iruntime_c/include -Igenerated
RT_SRCS := $(wildcard runtime_c/src/*.c)
RT_HDRS := $(wildcard runtime_c/src/*.h runtime_c/include/*.h) generated/hkd_model.h
RT_OBJS := $(patsubst runtime_c/src/%.c,build/runtime/%.o,$(RT_SRCS))

.PHONY: all venv generate check-generated test test-c test-asan test-tsan fuzz example example-mujoco install demo bench sim-suite compare campaign jump-grid clean \
  distclean FORCE
FORCE:
all: build/libhkd_runtime.a $(foreach r,$(ROBOT),build/$(r)/lib$(r)_hkd.so build/$(r)/lib$(r)_hkd.a)

# Static libraries: one runtime for any number of robot models (link libhkd_runtime.a + lib<robot>_hkd.a ...).
# Shared libraries: lib<robot>_hkd.so bundles its model with the runtime, for ctypes.
build/libhkd_runtime.a: $(RT_OBJS)
	rm -f $@ && ar rcs $@ $^

# --- Python environment ---------------------------------------------------------------------------------------
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -e '.[test]'
	touch $@
venv: $(STAMP)

# --- generated C -> libraries ---------------------------------------------------------------------------------
-include $(foreach r,$(ROBOTS),generated/$(r)/build.mk)

# Objects depend on the compiler flags too: a changed OPT, KERNEL_OPT or RT_OPT (or an edited flag line) rebuilds.
FLAGS_STAMP := build/flags.txt
FLAGS_NOW := $(CC) | $(STRICT_CFLAGS) | $(GEN_CFLAGS) | $(KERNEL_CFLAGS) | $(RT_CFLAGS) | $(ASAN_CFLAGS)
$(FLAGS_STAMP): FORCE
	@mkdir -p $(dir $@)
	@if [ "$$(cat $@ 2>/dev/null)" != '$(FLAGS_NOW)' ]; then echo '$(FLAGS_NOW)' > $@; fi

build/%_model.o: generated/%_model.c generated/hkd_model.h $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(STRICT_CFLAGS) $(INCLUDES) -I$(dir $<) -c $< -o $@

build/runtime/%.o: runtime_c/src/%.c $(RT_HDRS) $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(RT_CFLAGS) $(RT_INCLUDES) -c $< -o $@

build/asan/%.o: generated/%.c $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(ASAN_CFLAGS) -O0 $(INCLUDES) -I$(dir $<) -c $< -o $@

build/%.o: generated/%.c $(FLAGS_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(GEN_CFLAGS) $(INCLUDES) -c $< -o $@

define ROBOT_LIB
$(1)_OBJS := $$(patsubst generated/%.c,build/%.o,$$($(2)_GEN_SRCS) $$($(2)_MODEL_SRC))
$$(filter build/$(1)/$(1)_q_function_%,$$($(1)_OBJS)): GEN_CFLAGS := $$(KERNEL_CFLAGS)
build/$(1)/lib$(1)_hkd.so: $$($(1)_OBJS) $$(RT_OBJS)
	$$(CC) -shared -o $$@ $$^ -lm -pthread
build/$(1)/lib$(1)_hkd.a: $$($(1)_OBJS)
	rm -f $$@ && ar rcs $$@ $$^
build/$(1)/test_runtime: runtime_c/tests/test_runtime.c build/$(1)/lib$(1)_hkd.a build/libhkd_runtime.a
	$$(CC) $$(TOOLS_CFLAGS) $$(RT_INCLUDES) -DHKD_MODEL_FN=$(1)_model $$< build/$(1)/lib$(1)_hkd.a \
	  build/libhkd_runtime.a -lm -o $$@
# Sanitizer build in build/asan/: runtime and C tests at -O1, generated model at -O0 (10x faster to compile).
$(1)_ASAN_OBJS := $$(patsubst generated/%.c,build/asan/%.o,$$($(2)_GEN_SRCS) $$($(2)_MODEL_SRC))
build/asan/$(1)/test_runtime: runtime_c/tests/test_runtime.c $$(RT_SRCS) $$(RT_HDRS) $$($(1)_ASAN_OBJS)
	@mkdir -p $$(dir $$@)
	$$(CC) $$(ASAN_CFLAGS) -O1 $$(RT_INCLUDES) -DHKD_MODEL_FN=$(1)_model $$< $$(RT_SRCS) $$($(1)_ASAN_OBJS) -lm -o $$@
build/$(1)/test_controller: runtime_c/tests/test_controller.c build/$(1)/lib$(1)_hkd.a build/libhkd_runtime.a
	$$(CC) $$(TOOLS_CFLAGS) $$(RT_INCLUDES) -DHKD_MODEL_FN=$(1)_model $$< build/$(1)/lib$(1)_hkd.a \
	  build/libhkd_runtime.a -lm -o $$@
build/asan/$(1)/test_controller: runtime_c/tests/test_controller.c $$(RT_SRCS) $$(RT_HDRS) $$($(1)_ASAN_OBJS)
	@mkdir -p $$(dir $$@)
	$$(CC) $$(ASAN_CFLAGS) -O1 $$(RT_INCLUDES) -DHKD_MODEL_FN=$(1)_model $$< $$(RT_SRCS) $$($(1)_ASAN_OBJS) -lm -o $$@
build/$(1)/bench_model: bench/c/bench_model.c build/$(1)/lib$(1)_hkd.a
	$$(CC) $$(TOOLS_CFLAGS) $$(INCLUDES) -DHKD_MODEL_FN=$(1)_model $$< build/$(1)/lib$(1)_hkd.a -lm -o $$@
endef
$(foreach r,$(ROBOTS),$(eval $(call ROBOT_LIB,$(r),$(shell echo $(r) | tr a-z A-Z))))

# --- Python-side targets --------------------------------------------------------------------------------------
generate: $(STAMP)
	$(VPY) -m codegen.cli generate $(ROBOT)

check-generated: $(STAMP)
	$(VPY) -m codegen.cli check-generated

# C tests of the runtime, plain and under AddressSanitizer + UndefinedBehaviorSanitizer; make test runs both.
# One program with every robot: the runtime linked once, each model library beside it.
build/test_runtime_all: runtime_c/tests/test_runtime.c build/libhkd_runtime.a $(foreach r,$(ROBOTS),build/$(r)/lib$(r)_hkd.a)
	$(CC) $(TOOLS_CFLAGS) $(RT_INCLUDES) -D'HKD_MODEL_LIST=$(foreach r,$(ROBOTS),X($(r)_model))' $< \
	  $(foreach r,$(ROBOTS),build/$(r)/lib$(r)_hkd.a) build/libhkd_runtime.a -lm -o $@

test-c: $(foreach r,$(ROBOT),build/$(r)/test_runtime build/$(r)/test_controller) build/test_runtime_all \
  build/a1/test_async
	@for r in $(ROBOT); do build/$$r/test_runtime && build/$$r/test_controller || exit 1; done
	@build/a1/test_async
	@build/test_runtime_all
test-asan: $(foreach r,$(ROBOT),build/asan/$(r)/test_runtime build/asan/$(r)/test_controller)
	@for r in $(ROBOT); do for t in test_runtime test_controller; do ASAN_OPTIONS=detect_leaks=1 \
	  UBSAN_OPTIONS=print_stacktrace=1 build/asan/$$r/$$t || exit 1; done; done

# The two-thread mode (runtime_c/tests/test_async.c, A1): plain, and under ThreadSanitizer with the runtime
# instrumented (the generated model, which keeps no shared state, is linked as built).
build/a1/test_async: runtime_c/tests/test_async.c build/a1/liba1_hkd.a build/libhkd_runtime.a
	$(CC) $(TOOLS_CFLAGS) $(RT_INCLUDES) -DHKD_MODEL_FN=a1_model $< build/a1/liba1_hkd.a build/libhkd_runtime.a \
	  -lm -pthread -o $@
build/tsan/test_async: runtime_c/tests/test_async.c $(RT_SRCS) $(RT_HDRS) build/a1/liba1_hkd.a
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -g -O1 -fsanitize=thread -Wall -Wextra -Wno-unused-parameter $(RT_INCLUDES) -DHKD_MODEL_FN=a1_model \
	  $< $(RT_SRCS) build/a1/liba1_hkd.a -lm -pthread -o $@
test-tsan: build/tsan/test_async
	TSAN_OPTIONS=halt_on_error=1 build/tsan/test_async

# Seeded random-input driver (runtime_c/tests/fuzz_runtime.c): the runtime under ASan + UBSan (plus float-to-int
# overflow checks) with the A1 model; `build/asan/fuzz_runtime SEED 1 I` replays input I alone.
FUZZ_SEED ?= 1
FUZZ_INPUTS ?= 20000
FUZZ_CI_INPUTS ?= 10000
build/asan/fuzz_runtime: runtime_c/tests/fuzz_runtime.c $(RT_SRCS) $(RT_HDRS) $(a1_ASAN_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(ASAN_CFLAGS) -fsanitize=float-cast-overflow -O1 $(RT_INCLUDES) -DHKD_MODEL_FN=a1_model $< $(RT_SRCS) \
	  $(a1_ASAN_OBJS) -lm -o $@
fuzz: build/asan/fuzz_runtime
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 build/asan/fuzz_runtime $(FUZZ_SEED) $(FUZZ_INPUTS)

# Builds on both cores first (the generated per-mode functions take about a minute), then tests one at a time.
TEST_BINS := $(foreach r,$(ROBOT),build/$(r)/test_runtime build/asan/$(r)/test_runtime build/$(r)/test_controller \
  build/asan/$(r)/test_controller) build/test_runtime_all build/a1/test_async build/tsan/test_async
test: $(STAMP)
	$(MAKE) --no-print-directory -j2 all $(TEST_BINS)
	$(MAKE) --no-print-directory test-c test-asan test-tsan fuzz example example-mujoco FUZZ_INPUTS=$(FUZZ_CI_INPUTS)
	$(VPY) -m pytest

# --- install and the example that links the installed libraries ------------------------------------------------
PREFIX ?= /usr/local
install: all
	install -d $(PREFIX)/include/hkd $(PREFIX)/lib
	install -m 644 runtime_c/include/hkd_mpc.h runtime_c/include/hkd_constants.h generated/hkd_model.h \
	  $(PREFIX)/include/hkd
	install -m 644 build/libhkd_runtime.a $(foreach r,$(ROBOT),build/$(r)/lib$(r)_hkd.a) $(PREFIX)/lib
	install -m 755 $(foreach r,$(ROBOT),build/$(r)/lib$(r)_hkd.so) $(PREFIX)/lib

EXAMPLE_PREFIX := build/install
example: all
	@$(MAKE) --no-print-directory install PREFIX=$(EXAMPLE_PREFIX) ROBOT=a1 > /dev/null
	$(CC) $(TOOLS_CFLAGS) examples/stand_replan.c -I$(EXAMPLE_PREFIX)/include/hkd -L$(EXAMPLE_PREFIX)/lib \
	  -l:liba1_hkd.a -l:libhkd_runtime.a -lm -o build/stand_replan
	build/stand_replan

# The whole controller in C on MuJoCo's C API (examples/mujoco_c): each robot's trot at 0.5 then 1.0 m/s, no Python
# at run time; `hkd export-c` writes its configuration header from sim/controller.toml and the motion file.
MUJOCO_PY_DIR = $$($(VPY) -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')
EXAMPLE_ROBOTS = a1 mini_cheetah
define MUJOCO_EXAMPLE
build/examples/$(1)_trot_fast.h: $$(STAMP) sim/controller.toml sim/motions/trot_fast.toml sim/controller_c.py \
  robots/$(1)/robot.toml
	$$(VPY) -m sim.cli export-c --robot $(1) --motion trot_fast --out $$@
build/examples/mujoco_loop_$(1): examples/mujoco_c/mujoco_loop.c build/examples/$(1)_trot_fast.h \
  build/$(1)/lib$(1)_hkd.a build/libhkd_runtime.a
	mj=$$(MUJOCO_PY_DIR) && $$(CC) $$(TOOLS_CFLAGS) $$(RT_INCLUDES) -Ibuild/examples -isystem $$$$mj/include \
	  '-DEXPORT_HEADER="$(1)_trot_fast.h"' -DROBOT_MODEL=$(1)_model $$< build/$(1)/lib$(1)_hkd.a \
	  build/libhkd_runtime.a $$$$(ls $$$$mj/libmujoco.so.* | head -n 1) -Wl,-rpath,$$$$mj -lm -o $$@
endef
$(foreach r,$(EXAMPLE_ROBOTS),$(eval $(call MUJOCO_EXAMPLE,$(r))))
example-mujoco: $(foreach r,$(EXAMPLE_ROBOTS),build/examples/mujoco_loop_$(r))
	$(foreach r,$(EXAMPLE_ROBOTS),build/examples/mujoco_loop_$(r) robots/$(r)/$(r).xml &&) true

# The main demo: A1's leap in MuJoCo, headless; metrics, plots and (if GL is available) an MP4 in build/demo/.
# (A1's run-jump-run falls on some machines: docs/measurements.md, "The controller in C".)
demo: $(STAMP)
	$(MAKE) --no-print-directory -j2 all
	OPENBLAS_NUM_THREADS=1 $(VPY) -m sim.cli sim --robot a1 --motion leap --out build/demo \
	  --video build/demo/a1_leap.mp4

bench: $(STAMP) all $(foreach r,$(ROBOT),build/$(r)/bench_model)
	$(VPY) -m sim.cli bench $(ROBOT)
	$(VPY) -m bench.mode_study
	$(foreach r,$(ROBOT),$(VPY) -m bench.q_study $(r) &&) true
	OPENBLAS_NUM_THREADS=1 $(VPY) -m bench.mpc --robot $(ROBOT)
	OPENBLAS_NUM_THREADS=1 $(VPY) -m bench.cmpc_time --robot $(ROBOT)
	$(MAKE) --no-print-directory build/examples/mujoco_loop_a1 build/a1/test_async
	OPENBLAS_NUM_THREADS=1 $(VPY) -m bench.loop_speed
	build/a1/test_async

# Every motion on both robots in MuJoCo, with metrics and plots per run (build/sim/suite/, build/sim/suite.json).
sim-suite: $(STAMP) all
	OPENBLAS_NUM_THREADS=1 $(VPY) -m sim.suite

compare: $(STAMP) all
	OPENBLAS_NUM_THREADS=1 $(VPY) -m sim.compare

campaign: $(STAMP) all
	OPENBLAS_NUM_THREADS=1 $(VENV)/bin/hkd campaign campaigns/robustness.toml --workers 2

jump-grid: $(STAMP) all
	OPENBLAS_NUM_THREADS=1 $(VPY) -m sim.jump_grid

clean:
	rm -rf build
distclean: clean
	rm -rf $(VENV)
