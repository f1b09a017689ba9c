# navbot - one non-recursive Makefile for the whole tree.
#
#   make            build the libraries and the programs into build/
#   make demo       the main job (see README.md); output in out/
#   make test       every cmocka suite, corpus replay and scenario, then again from the
#                   sanitizer build (build/san); ends "N passed, N failed"
#   make bench      benchmarks (figures, never pass/fail)
#   make portcheck  the AI and firmware through avr-gcc (16-bit int, no FPU)
#   make firmware   the C167 image, with a C166 toolchain: FW_CC=<driver>
#                   (TASKING cc166; see docs/firmware.md, "Building for the real part")
#   make firmware-size  the image's flash and RAM against the evaluation board
#                   (avr-gcc estimate)
#   make sweep      seeded trials across fault conditions (docs/faults.md)
#   make fuzz       the libFuzzer targets, SECONDS=N each (default 60)
#   make deps       install missing Debian packages (run first by the above)
#
# Everything builds out of tree into $(BUILD); header dependencies come from
# -MMD -MP; libraries are found with pkg-config.  Sources are picked up by
# directory, so adding a .c file needs no edit here:
#   src/api/*.c        -> libapi.a   code shared around robot_api.h (portable C99)
#   src/api/host/*.c   -> libapi.a   shared host-only code (stdio, dispatch)
#   src/ai/*.c         -> libai.a    the AI (C99, portable)
#   src/sim/*.c        -> libsim.a   maps, quad tree, simulator, renderers
#   src/os/*.c, src/os/port/host/*.c -> libos.a  firmware on the host port
#   src/tools/NAME.c   -> bin/NAME   mapedit, botsim, botmon
#   tests/unit/test_LIB_*.c -> a cmocka suite linked with libLIB
#   tests/scenarios/*.sh    -> scenario tests run against bin/
#   tests/bench/*.c         -> benchmark programs run by `make bench`
#   tests/fuzz/fuzz_NAME.c  -> a libFuzzer target; `make test` replays
#                              tests/corpus/NAME/* through it, `make fuzz` fuzzes

.SUFFIXES:
.DELETE_ON_ERROR:
.SECONDARY:
.DEFAULT_GOAL := all

BUILD ?= build
B := $(BUILD)
PKG_CONFIG ?= pkg-config
OPT ?= -O2 -g
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
ifeq ($(filter -j%,$(MAKEFLAGS)),)
  MAKEFLAGS += -j$(JOBS)
endif
V ?= 0
ifeq ($(V),1)
  Q :=
  say = @true
else
  Q := @
  say = @printf '  %-6s %s\n'
endif

WARN := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
        -Wpointer-arith -Wvla -Wformat=2 -Wundef -Wno-format-truncation
HOST_STD := -std=c11 -D_POSIX_C_SOURCE=200809L
PORT_STD := -std=c99
CPPFLAGS := -Iinclude -Isrc
DEPFLAGS = -MMD -MP

# Sanitizer build: `make SAN=1 ...` builds everything into build/san with
# AddressSanitizer (and LeakSanitizer) and UBSan at -O1; every program links
# tests/san_hooks.c (the runtimes' defaults: known library leaks, halt on
# any undefined behaviour).  `make test` runs this build's suites too.
SAN_B := $(BUILD)/san
ifeq ($(SAN),1)
  B := $(SAN_B)
  SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
  OPT := -O1 -g
  SAN_OBJ = $(B)/obj/tests/san_hooks.o
endif

# pkg-config, evaluated once and only when a recipe first needs it (so that
# `make deps` has installed the packages by then).
define lazy_pkg
$(1) = $$(eval $(1) := $$(shell $(PKG_CONFIG) $(2)))$$($(1))
endef
$(eval $(call lazy_pkg,PKG_CFLAGS,--cflags ccd cairo osmesa cmocka))
$(eval $(call lazy_pkg,SIM_LIBS,--libs ccd cairo osmesa))
$(eval $(call lazy_pkg,CMOCKA_LIBS,--libs cmocka))

# ---------------------------------------------------------------------------
# Debian packages, and why each is needed (docs/build.md says more):
#   libccd-dev      convex collision of the robot body (simulator)
#   libcairo2-dev   2D drawing, PNG/SVG/PDF output (mapedit, botsim, botmon)
#   libosmesa6-dev  offscreen OpenGL for the 3D frames (botsim --3d)
#   libcmocka-dev   unit tests and mocks
#   pkg-config      finding the above
#   gcc-avr avr-libc  a 16-bit-int compiler for `make portcheck`
#   clang libclang-rt-14-dev  libFuzzer and sanitizer runtimes
#   valgrind        callgrind's instruction counts for `make bench` (bench_ai)
DEBS := libccd-dev libcairo2-dev libosmesa6-dev libcmocka-dev pkg-config \
        gcc-avr avr-libc clang libclang-rt-14-dev valgrind

.PHONY: deps
deps: $(BUILD)/.deps-ok

$(BUILD)/.deps-ok: Makefile
	@mkdir -p $(@D)
	@missing=""; \
	for p in $(DEBS); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'ok installed' || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "deps: installing$$missing"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get install -y -q $$missing >/dev/null || { apt-get update -q >/dev/null && apt-get install -y -q $$missing >/dev/null; } \
	      || { echo "deps: apt-get failed for:$$missing" >&2; exit 1; }; \
	  else \
	    echo "deps: missing packages; run: sudo apt-get install$$missing" >&2; exit 1; \
	  fi; \
	fi
	@touch $@

# ---------------------------------------------------------------------------
# Sources and objects

API_SRC := $(wildcard src/api/*.c) $(wildcard src/api/host/*.c)
PORT_API_SRC := $(wildcard src/api/*.c)
AI_SRC  := $(wildcard src/ai/*.c)
SIM_SRC := $(wildcard src/sim/*.c)
OS_SRC  := $(wildcard src/os/*.c) $(wildcard src/os/port/host/*.c)
TOOLS   := $(basename $(notdir $(wildcard src/tools/*.c)))
UNIT_SRC := $(wildcard tests/unit/test_*.c)
MOCK_SRC := $(wildcard tests/mocks/*.c)
BENCH_SRC := $(wildcard tests/bench/*.c)
FUZZ_SRC := $(wildcard tests/fuzz/fuzz_*.c)

obj = $(patsubst %.c,$(B)/obj/%.o,$(1))

AVR_CC ?= avr-gcc
AVR_FLAGS := -mmcu=atmega2560 -std=c99 -Wall -Wextra -Werror -Os -Iinclude -Isrc -DNAVBOT_PORTCHECK
PORT_SRC = $(AI_SRC) $(PORT_API_SRC) $(wildcard src/os/*.c) $(wildcard src/os/port/c167/*.c)
PORT_OBJ = $(patsubst %.c,$(BUILD)/avr/%.o,$(PORT_SRC))

LIBAPI := $(B)/lib/libapi.a
LIBAI  := $(B)/lib/libai.a
LIBSIM := $(B)/lib/libsim.a
LIBOS  := $(B)/lib/libos.a
ALL_LIBS := $(LIBSIM) $(LIBAI) $(LIBOS) $(LIBAPI)

BINS := $(addprefix $(B)/bin/,$(TOOLS))
UNITS := $(patsubst tests/unit/%.c,$(B)/tests/%,$(UNIT_SRC))
BENCHES := $(patsubst tests/bench/%.c,$(B)/bench/%,$(BENCH_SRC))
REPLAYS := $(patsubst tests/fuzz/%.c,$(B)/fuzz-replay/%,$(FUZZ_SRC))

ALL_OBJ := $(call obj,$(API_SRC) $(AI_SRC) $(SIM_SRC) $(OS_SRC) $(UNIT_SRC) $(MOCK_SRC) \
             $(BENCH_SRC) $(FUZZ_SRC) tests/fuzz/replay_main.c tests/san_hooks.c $(addprefix src/tools/,$(addsuffix .c,$(TOOLS))))

# The AI, the firmware and the shared API code are C99 for embedded
# compilers; everything else is C11 host code.
$(B)/obj/src/ai/%.o: STD := $(PORT_STD)
$(B)/obj/src/os/%.o: STD := $(PORT_STD)
$(B)/obj/src/api/%.o: STD := $(PORT_STD)
$(B)/obj/src/api/host/%.o: STD := $(HOST_STD)
STD := $(HOST_STD)

$(B)/obj/%.o: %.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) CC $<
	$(Q)$(CC) $(STD) $(OPT) $(WARN) $(SANFLAGS) $(CPPFLAGS) $(PKG_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(LIBAPI): $(call obj,$(API_SRC))
$(LIBAI):  $(call obj,$(AI_SRC))
$(LIBSIM): $(call obj,$(SIM_SRC))
$(LIBOS):  $(call obj,$(OS_SRC))
$(ALL_LIBS):
	@mkdir -p $(@D)
	@rm -f $@
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^ $(if $^,,$(B)/obj/empty.o)

# An archive with no members is still a valid library to link against.
$(B)/obj/empty.o: | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(Q)echo 'typedef int navbot_empty_unit;' | $(CC) -x c -c - -o $@
$(ALL_LIBS): | $(B)/obj/empty.o

LDLIBS = $(SIM_LIBS) $(CMOCKA_LIBS) -lm

$(B)/bin/%: $(B)/obj/src/tools/%.o $(ALL_LIBS) $(SAN_OBJ)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(OPT) $(SANFLAGS) $< $(SAN_OBJ) $(ALL_LIBS) $(LDLIBS) -o $@

# Unit suites: tests/unit/test_LIB_NAME.c links with libLIB (+ libapi);
# AI suites link the cmocka mock of robot_api.h instead of any body.
unit_lib = $(word 2,$(subst _, ,$(notdir $(1))))
MOCK_OBJ := $(call obj,$(MOCK_SRC))
$(B)/tests/%: $(B)/obj/tests/unit/%.o $(ALL_LIBS) $(MOCK_OBJ) $(SAN_OBJ)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(OPT) $(SANFLAGS) $< $(SAN_OBJ) $(WRAP_$*) $(if $(filter ai,$(call unit_lib,$*)),$(MOCK_OBJ) $(LIBAI),$(ALL_LIBS)) $(LDLIBS) -o $@

$(B)/bench/%: $(B)/obj/tests/bench/%.o $(ALL_LIBS) $(SAN_OBJ)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(OPT) $(SANFLAGS) $< $(WRAP_$*) $(SAN_OBJ) $(ALL_LIBS) $(LDLIBS) -o $@

# bench_sim times the simulator's subsystems through wrappers of its own.
WRAP_bench_sim := -Wl,--wrap=drive_tick -Wl,--wrap=collide_move -Wl,--wrap=ir_tick -Wl,--wrap=sonar_tick
# test_sim_session makes the collision cache's tree query fail.
WRAP_test_sim_session := -Wl,--wrap=qt_candidates

# Fuzz targets: the same source is linked with a small main that replays
# files (gcc, for `make test`) or with libFuzzer (clang, for `make fuzz`).
$(B)/fuzz-replay/%: $(B)/obj/tests/fuzz/%.o $(B)/obj/tests/fuzz/replay_main.o $(SAN_OBJ) $(ALL_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(OPT) $(SANFLAGS) $^ $(LDLIBS) -o $@

FUZZ_CC ?= clang
FUZZ_FLAGS := -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -O1 -g
# (src/sim's hardware-in-the-loop needs the firmware's host port: OS_SRC.)
$(BUILD)/fuzz/%: tests/fuzz/%.c $(API_SRC) $(SIM_SRC) $(OS_SRC) tests/san_hooks.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) FUZZ $@
	$(Q)$(FUZZ_CC) -std=c11 -D_POSIX_C_SOURCE=200809L $(FUZZ_FLAGS) $(CPPFLAGS) $(PKG_CFLAGS) \
	  $< $(API_SRC) $(SIM_SRC) $(OS_SRC) tests/san_hooks.c $(SIM_LIBS) -lm -o $@

-include $(ALL_OBJ:.o=.d)

# ---------------------------------------------------------------------------
# Top-level targets

.PHONY: all build demo test unit scenarios bench portcheck fuzz clean
all: build

build: $(ALL_LIBS) $(BINS) $(UNITS) $(BENCHES) $(REPLAYS)

demo: all
	@NAVBOT_BIN=$(abspath $(B)/bin) sh tests/demo.sh

# `make test` runs everything twice: the normal build, then (tagged "san:")
# the suites, corpus replays and scenarios of the sanitizer build, built by
# a sub-make with SAN=1 into $(SAN_B).  `make SAN=1 test` runs only the
# latter.  Any sanitizer report fails the test it came from (tests/run.sh).
SCENARIOS := $(sort $(wildcard tests/scenarios/*.sh))
san_path = $(patsubst $(B)/%,$(SAN_B)/%,$(1))
ifeq ($(SAN),1)
  SAN_PASS :=
else
  SAN_PASS := --tag san: --bin $(abspath $(SAN_B)/bin) \
    $(call san_path,$(UNITS) $(REPLAYS)) $(SCENARIOS)
endif

.PHONY: san-build san-units
san-build: | $(BUILD)/.deps-ok
	+$(Q)$(MAKE) --no-print-directory SAN=1 san-units
san-units: $(UNITS) $(REPLAYS) $(BINS)

test: build $(PORT_OBJ) $(if $(SAN_PASS),san-build)
	@sh tests/portcheck.sh $(PORT_OBJ)
	@NAVBOT_BIN=$(abspath $(B)/bin) NAVBOT_TESTS=$(abspath $(B)/tests) \
	  sh tests/run.sh $(UNITS) $(REPLAYS) $(SCENARIOS) $(SAN_PASS)

bench: all $(PORT_OBJ)
	@NAVBOT_BIN=$(abspath $(B)/bin) sh tests/bench.sh $(BENCHES)
	@echo "== firmware sizes (make portcheck, make firmware-size)"
	@sh tests/portcheck.sh $(PORT_OBJ)
	@$(FW_SIZE)

# `make sweep`: seeded botsim trials across fault conditions, in parallel on
# the local cores (tests/sweep.plan; docs/faults.md).  Results, tables and
# plot in out/sweep/.  SWEEP_ARGS adds options, e.g. SWEEP_ARGS='--jobs 8'.
.PHONY: sweep
sweep: $(BINS)
	@sh tests/sweep.sh --plan tests/sweep.plan --bin $(abspath $(B)/bin) --out out/sweep $(SWEEP_ARGS)

# `make fuzz SECONDS=N` runs every fuzz target for N seconds (default 60)
# from its committed corpus; new crash inputs land in $(BUILD)/fuzz/.  An
# input that takes more than FUZZ_TIMEOUT seconds counts as a crash too.
SECONDS ?= 60
FUZZ_TIMEOUT ?= 10
fuzz: $(BUILD)/.deps-ok
	@for f in $(FUZZ_SRC); do n=$$(basename $$f .c); \
	  $(MAKE) --no-print-directory $(BUILD)/fuzz/$$n || exit 1; \
	  c=tests/corpus/$${n#fuzz_}; mkdir -p $(BUILD)/fuzz/$$n.corpus; \
	  echo "fuzz: $$n for $(SECONDS)s"; \
	  $(BUILD)/fuzz/$$n -max_total_time=$(SECONDS) -timeout=$(FUZZ_TIMEOUT) -artifact_prefix=$(BUILD)/fuzz/$$n- \
	    $(BUILD)/fuzz/$$n.corpus $$c || exit 1; done

# ---------------------------------------------------------------------------
# portcheck: the portable code (src/ai, src/api/*.c, src/os/*.c and the
# C167 port) through avr-gcc, a compiler with 16-bit int and no FPU.  It
# fails on any warning, on any floating-point helper call (__addsf3 and
# friends), and on malloc/free or stdio, then reports code and data sizes.
$(BUILD)/avr/%.o: %.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) AVRCC $<
	$(Q)$(AVR_CC) $(AVR_FLAGS) -MMD -MP -c $< -o $@
-include $(wildcard $(BUILD)/avr/src/*/*.d $(BUILD)/avr/src/*/*/*.d $(BUILD)/avr/src/*/*/*/*.d)

portcheck: $(PORT_OBJ)
	@sh tests/portcheck.sh $(PORT_OBJ)

clean:
	rm -rf $(BUILD) out

# ---------------------------------------------------------------------------
# Firmware (issue 5): the C167 build of the robot, and its size.
#
#   make firmware FW_CC=driver   build $(BUILD)/firmware/navbot.elf with a
#                                C166 compiler driver that takes sources,
#                                -D/-I and -o in one command (TASKING's
#                                cc166 control program); FW_CFLAGS and
#                                FW_LDFLAGS are its flags.  Only compilers
#                                c167_port.h has interrupt syntax for are
#                                accepted (Keil C166, TASKING); any other
#                                stops at an #error there, because its
#                                image would take no interrupts.  Keil
#                                compiles file by file (C166, L166): use
#                                its project with these sources and
#                                -DOS_PORT_C167 (docs/firmware.md)
#   make firmware-size           code and RAM of the firmware image (the AI,
#                                src/api and src/os) from the portcheck
#                                objects, against the evaluation board
#
# The image is src/os/*.c and src/os/port/c167/*.c (main() wires the AI),
# src/api/*.c and src/ai/*.c, compiled with OS_PORT_C167 so os_port.h picks
# the real-register port.  No C166 toolchain exists here, so `make firmware`
# without one stops with a message instead of pretending.
FW_SRC = $(wildcard src/os/*.c) $(wildcard src/os/port/c167/*.c) $(PORT_API_SRC) $(AI_SRC)
FW_DIR := $(BUILD)/firmware
FW_CC ?=
FW_SIZE ?=
FW_CFLAGS ?=
FW_LDFLAGS ?=
FW_FLASH := 262144
FW_RAM := 131072

.PHONY: firmware firmware-size
firmware:
	@if [ -z "$(FW_CC)" ]; then \
	  echo "make firmware: no C166 toolchain given." >&2; \
	  echo "  Use: make firmware FW_CC=<C166 compiler driver> [FW_CFLAGS=...] [FW_LDFLAGS=...]" >&2; \
	  echo "  (Keil C166 or TASKING: c167_port.h has no interrupt syntax for others);" >&2; \
	  echo "  docs/firmware.md lists what the build needs.  Nothing was built." >&2; \
	  exit 2; \
	fi
	@command -v $(FW_CC) >/dev/null 2>&1 || { echo "make firmware: $(FW_CC) not found on PATH" >&2; exit 2; }
	@mkdir -p $(FW_DIR)
	$(say) FWCC navbot.elf
	$(Q)$(FW_CC) $(FW_CFLAGS) -DOS_PORT_C167 -Iinclude -Isrc $(FW_SRC) $(FW_LDFLAGS) -o $(FW_DIR)/navbot.elf
	$(Q)if [ -n "$(FW_SIZE)" ] && command -v $(FW_SIZE) >/dev/null 2>&1; then $(FW_SIZE) $(FW_DIR)/navbot.elf; fi

# avr-gcc (16-bit int and pointers, like the C167 in its small and medium
# memory models) stands in for the C166 compiler here; its code density is
# not the C167's, so these are estimates.  Const tables count as flash, as
# they are placed in ROM on the C167; the stack is not included.
# The sonar suites see what the firmware passes the shared classifier.
WRAP_test_os_sonar := -Wl,--wrap=pw_classify
WRAP_test_os_e2e := -Wl,--wrap=pw_classify

FW_SIZE = avr-size -t $(PORT_OBJ) | awk -v flash=$(FW_FLASH) -v ram=$(FW_RAM) 'END { \
	  printf "firmware (avr-gcc proxy): flash %d B of %d (%.1f%%), RAM %d B of %d (%.1f%%)\n", \
	    $$1 + $$2, flash, 100 * ($$1 + $$2) / flash, $$2 + $$3, ram, 100 * ($$2 + $$3) / ram }'

firmware-size: $(PORT_OBJ)
	@$(FW_SIZE)
