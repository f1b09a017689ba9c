# navbot - one non-recursive Makefile for the whole tree.
#
#   make            build the libraries and the programs into build/
#   make demo       the main job (see README.md); output in out/
#   make test       portcheck, every cmocka suite, corpus replay and scenario, then
#                   again from the sanitizer build (build/san); ends "N passed, N failed"
#   make unit       the cmocka suites alone (plain build): the quick loop, under 30 s
#   make scenarios  the scenario scripts alone (plain build)
#   make bench      benchmarks (figures, never pass/fail)
#   make portcheck  the AI and firmware through avr-gcc (16-bit int, no FPU)
#   make firmware   the C167 image, with a C166 toolchain: FW_CC=<driver>
#                   (TASKING cc166; see docs/firmware.md, "Building for the real part")
#   make firmware-size  the image's flash and RAM against the evaluation board
#                   (avr-gcc estimate)
#   make sweep      seeded trials across fault conditions (docs/faults.md)
#   make fuzz       the libFuzzer targets, SECONDS=N each (default 60)
#   make install    the tools, headers, AIs, models, maps and navbot.pc under
#                   PREFIX (default /usr/local), DESTDIR staged; make uninstall
#   make deps       install missing Debian packages (the only target that may
#                   run the package manager; the others only check and say)
#
# Everything builds out of tree into $(BUILD); header dependencies come from
# -MMD -MP; libraries are found with pkg-config.  Sources are picked up by
# directory, so adding a .c file needs no edit here.  Each folder of src/ is
# one static library (the table below, and docs/build.md); a library may use
# only the libraries its LIB_USES names, and `make test` checks that
# (tests/scenarios/lib_deps.sh):
#   tests/unit/test_LIB_*.c -> a cmocka suite (AI suites link the mock of robot_api.h)
#   tests/scenarios/*.sh    -> scenario tests run against bin/
#   tests/bench/*.c         -> benchmark programs run by `make bench`
#   tests/bench/*.cc        -> a benchmark's C++ peer (PEER_bench_NAME below)
#   tests/fuzz/fuzz_NAME.c  -> a libFuzzer target; `make test` replays
#                              tests/corpus/NAME/* through it, `make fuzz` fuzzes

.SUFFIXES:
.DELETE_ON_ERROR:
.SECONDARY:
.DEFAULT_GOAL := all

NAVBOT_VERSION := 0.3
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
# The portable C (the AI, the firmware, the shared protocol code) runs on a
# 16-bit-int part where a silent narrowing is a wrong answer, not a warning.
PORT_WARN := -Wconversion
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

# ---------------------------------------------------------------------------
# Debian packages, and why each is needed (docs/build.md says more):
#   libccd-dev      convex collision of the robot body (simulator)
#   libcairo2-dev   2D drawing, SVG/PDF output (mapedit, botsim, botmon)
#   zlib1g-dev      the frames' PNG writer (src/sim/draw/draw_png.c: zlib's deflate at level 1, in bands)
#   libosmesa6-dev  offscreen OpenGL for the 3D frames (botsim --3d)
#   libcmocka-dev   unit tests and mocks
#   pkg-config      finding the above
#   gcc-avr avr-libc  a 16-bit-int compiler for `make portcheck`
#   clang libclang-rt-14-dev  libFuzzer and sanitizer runtimes
#   valgrind        callgrind's instruction counts for `make bench` (bench_ai)
#   libbox2d-dev g++  Box2D (C++), bench_qt's peer: the same rays cast by it
#   libmicrohttpd-dev  the live view's embedded HTTP server (botsim, botmon, mapedit --serve)
#   libavcodec-dev libavformat-dev libswscale-dev libavutil-dev
#                   FFmpeg's libraries: botsim --video encodes, muxes and converts its frames
#   ffmpeg          ffprobe, which the video test reads a written video back with
#   chromium chromium-driver  headless Chromium and its WebDriver, the live view's browser test
#   python3         the browser test's WebDriver client and the view scenarios (standard library only)
DEBS := libccd-dev libcairo2-dev zlib1g-dev libosmesa6-dev libcmocka-dev pkg-config \
        gcc-avr avr-libc clang libclang-rt-14-dev valgrind libbox2d-dev g++ libmicrohttpd-dev \
        libavcodec-dev libavformat-dev libswscale-dev libavutil-dev ffmpeg chromium chromium-driver python3

# `make deps` installs what is missing (as root; otherwise it prints the
# command).  Every build checks the same list first and stops with that
# command when something is missing: a normal build never runs apt-get.
deps_missing = missing=""; \
	for p in $(DEBS); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'ok installed' || missing="$$missing $$p"; done

.PHONY: deps
deps:
	@mkdir -p $(BUILD)
	@$(deps_missing); \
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
	@touch $(BUILD)/.deps-ok

$(BUILD)/.deps-ok: Makefile
	@mkdir -p $(@D)
	@$(deps_missing); \
	if [ -n "$$missing" ]; then \
	  echo "build: missing Debian packages:$$missing" >&2; \
	  echo "  run 'make deps' (as root) to install them (docs/build.md says why each is needed)" >&2; exit 1; \
	fi
	@touch $@

# pkg-config, evaluated once and only when a recipe first needs it (after
# the package check above has passed).
define lazy_pkg
$(1) = $$(eval $(1) := $$(shell $(PKG_CONFIG) $(2)))$$($(1))
endef
$(eval $(call lazy_pkg,PKG_CFLAGS,--cflags ccd cairo zlib osmesa cmocka libmicrohttpd libavcodec libavformat libswscale libavutil))
$(eval $(call lazy_pkg,CMOCKA_LIBS,--libs cmocka))
$(eval $(call lazy_pkg,BOX2D_CFLAGS,--cflags box2d))
$(eval $(call lazy_pkg,BOX2D_LIBS,--libs box2d))

# ---------------------------------------------------------------------------
# The libraries: one a folder, and which each may use.  The order of LIBS is
# the link order (a library before those it uses).  LIB_PKG_x are the
# pkg-config packages x's own code calls.  docs/build.md has this table in
# words; tests/scenarios/lib_deps.sh checks every include and every symbol
# against it (`make print-libs` prints it for that check).

LIBS := run board draw video sim world view apihost os c167 link api ai

LIB_DIR_api     := src/api
LIB_DIR_link    := src/api/link
LIB_DIR_apihost := src/api/host
LIB_DIR_ai      := src/ai
LIB_DIR_world   := src/sim/world
LIB_DIR_sim     := src/sim
LIB_DIR_draw    := src/sim/draw
LIB_DIR_run     := src/sim/run
LIB_DIR_video   := src/sim/video
LIB_DIR_os      := src/os
LIB_DIR_c167    := src/os/port/host/c167
LIB_DIR_board   := src/os/port/host/board
LIB_DIR_view    := src/tools/view

LIB_USES_api     :=
LIB_USES_link    :=
LIB_USES_apihost := link api
LIB_USES_ai      :=
LIB_USES_world   := apihost
LIB_USES_sim     := world apihost api
LIB_USES_draw    := sim world apihost api
LIB_USES_os      := c167 link api
LIB_USES_c167    :=
LIB_USES_board   := os c167 apihost link api
LIB_USES_run     := draw video sim world board view os c167 apihost link api
LIB_USES_video   := apihost
LIB_USES_view    := apihost link api

LIB_PKG_sim  := ccd
LIB_PKG_draw := cairo zlib osmesa
LIB_PKG_view := libmicrohttpd
LIB_PKG_video := libavformat libavcodec libswscale libavutil

# Sources a build makes: the live view's page, embedded into libview as a
# C array (the page stays a real file, src/tools/view/view.html).
LIB_GEN_view := $(B)/gen/view_page.c

# Header-only folders any library may include: the API itself (include/)
# and the firmware's port boundary, which every port implements.
LIB_HEADERS := include src/os/port

# Portable C99 (embedded compilers), with -Wconversion; the simulated chip
# and board are C99 like the firmware they carry; the rest is C11 host code.
PORT_LIBS := api link ai os
C99_LIBS := c167 board

# The programs, and the libraries each is linked with (with all they use).
TOOLS := $(basename $(notdir $(wildcard src/tools/*.c)))
TOOL_USES_mapedit   := draw world view apihost
TOOL_USES_botsim    := run
# botsim loads its AI at run time (src/sim/run/aiload.c): it exports the
# robot_api.h calls for the AI's shared object to call.  It reaches the
# drawing, the video and the live view only through plugins (PLUGINS
# below), loaded when a run asks for a picture, a frame, a video or
# --serve: it links neither libdraw, libvideo nor libview nor their
# packages (TOOL_LOADS), and exports what the plugins call back.
TOOL_LOADS_botsim   := draw video view
TOOL_LDFLAGS_botsim = -pthread -Wl,--dynamic-list=$(B)/robot_api.dynlist -Wl,--dynamic-list=$(B)/plugin_host.dynlist
TOOL_LTO_botsim = $(LTO)
TOOL_DEPS_botsim    := $(B)/robot_api.dynlist $(B)/plugin_host.dynlist
TOOL_USES_botmon    := draw world view apihost link
TOOL_USES_plotsweep := apihost
TOOL_PKG_plotsweep  := cairo

# uses_all L: every library L uses, directly or not; libs_for LIST: LIST
# with all they use, in link order; pkgs_for LIST: their packages.
uses_all = $(foreach u,$(LIB_USES_$(1)),$(u) $(call uses_all,$(u)))
libs_for = $(filter $(1) $(foreach l,$(1),$(call uses_all,$(l))),$(LIBS))
pkgs_for = $(sort $(foreach l,$(call libs_for,$(1)),$(LIB_PKG_$(l))))
# tool_libs T: the libraries program T links (its TOOL_USES with all they
# use, less those it only loads as plugins); tool_pkgs T: their packages.
tool_libs = $(filter-out $(TOOL_LOADS_$(1)),$(call libs_for,$(TOOL_USES_$(1))))
tool_pkgs = $(sort $(foreach l,$(call tool_libs,$(1)),$(LIB_PKG_$(l))))
lib_file = $(B)/lib/lib$(1).a

.PHONY: print-libs
print-libs:
	@$(foreach l,$(LIBS),echo "$(l) $(LIB_DIR_$(l)) uses: $(LIB_USES_$(l))";)
	@echo "headers $(LIB_HEADERS)"

# ---------------------------------------------------------------------------
# Sources and objects

lib_src = $(wildcard $(LIB_DIR_$(1))/*.c)
LIB_SRC := $(foreach l,$(LIBS),$(call lib_src,$(l)))
PORT_SRC_ALL := $(foreach l,$(PORT_LIBS),$(call lib_src,$(l)))
UNIT_SRC := $(wildcard tests/unit/test_*.c)
MOCK_SRC := $(wildcard tests/mocks/*.c)
BENCH_SRC := $(wildcard tests/bench/*.c)
BENCH_CXX_SRC := $(wildcard tests/bench/*.cc)
FUZZ_SRC := $(wildcard tests/fuzz/fuzz_*.c)

obj = $(patsubst %.c,$(B)/obj/%.o,$(1))
# A generated source's object: $(B)/gen/NAME.c -> $(B)/obj/gen/NAME.o.
gen_obj = $(patsubst $(B)/gen/%.c,$(B)/obj/gen/%.o,$(1))

AVR_CC ?= avr-gcc
AVR_FLAGS := -mmcu=atmega2560 -std=c99 -Wall -Wextra -Werror $(PORT_WARN) -Os -Iinclude -Isrc -DNAVBOT_PORTCHECK
# What goes on the robot: an AI (src/ai unless AI=DIR names another: a
# folder of .c files defining robot_ai, robot_ai.h), the portable shared
# code, the firmware and its real-chip port.  An AI from outside src/ai is
# compiled into its own object folder.
AI ?= src/ai
AI_DIR := $(patsubst %/,%,$(AI))
AI_SRC_PORT := $(wildcard $(AI_DIR)/*.c)
ifeq ($(abspath $(AI_DIR)),$(abspath src/ai))
  AI_PORT_OBJ := $(patsubst %.c,$(BUILD)/avr/%.o,$(AI_SRC_PORT))
else
  AI_PORT_B := $(BUILD)/avr/ai-ext$(subst /,_,$(abspath $(AI_DIR)))
  AI_PORT_OBJ := $(patsubst $(AI_DIR)/%.c,$(AI_PORT_B)/%.o,$(AI_SRC_PORT))
endif
FW_BODY_SRC = $(call lib_src,api) $(call lib_src,link) $(wildcard src/os/*.c) $(wildcard src/os/port/c167/*.c)
FW_SRC = $(AI_SRC_PORT) $(FW_BODY_SRC)
BODY_PORT_OBJ = $(patsubst %.c,$(BUILD)/avr/%.o,$(FW_BODY_SRC))
PORT_OBJ = $(AI_PORT_OBJ) $(BODY_PORT_OBJ)
PORTCHECK = sh tests/portcheck.sh --ai $(AI_DIR) $(AI_PORT_OBJ) --body $(BODY_PORT_OBJ)

ALL_LIBS := $(foreach l,$(LIBS),$(call lib_file,$(l)))
HOST_LIBS := $(call libs_for,run)

BINS := $(addprefix $(B)/bin/,$(TOOLS))
UNITS := $(patsubst tests/unit/%.c,$(B)/tests/%,$(UNIT_SRC))
BENCHES := $(patsubst tests/bench/%.c,$(B)/bench/%,$(BENCH_SRC))
REPLAYS := $(patsubst tests/fuzz/%.c,$(B)/fuzz-replay/%,$(FUZZ_SRC))

ALL_OBJ := $(call gen_obj,$(foreach l,$(LIBS),$(LIB_GEN_$(l)))) $(call obj,$(LIB_SRC) $(UNIT_SRC) $(MOCK_SRC) $(BENCH_SRC) $(FUZZ_SRC) \
             tests/fuzz/replay_main.c tests/san_hooks.c $(addprefix src/tools/,$(addsuffix .c,$(TOOLS))))

# The portable libraries are C99 with -Wconversion; the host port C99.
$(foreach l,$(PORT_LIBS),$(eval $(call obj,$(call lib_src,$(l))): STD := $(PORT_STD) $(PORT_WARN)))
$(foreach l,$(C99_LIBS),$(eval $(call obj,$(call lib_src,$(l))): STD := $(PORT_STD)))
STD := $(HOST_STD)

# Link-time optimization for botsim: the libraries' and the programs'
# objects carry their compiler's intermediate code beside the machine code
# (fat objects: every other program links the machine code as before), and
# botsim's link inlines across the modules (the session's many small calls
# of the simulator's, the radio's and the link's accessors every
# millisecond, the simulator's own between its models): some 20% of a
# run's CPU time.  The arithmetic does not change: C11 mode keeps
# -ffp-contract=off, and nothing else is relaxed, so runs stay bit for bit
# the same.  Every other link says -fno-lto (gcc would otherwise optimize
# any link of such objects whole, and slowly): bench_sim's too, whose
# wrappers (--wrap) would not see the calls LTO resolves inside its code;
# bench_botsim times botsim as built.  The sanitizer build has none.
LTO := -flto=auto -ffat-lto-objects
NO_LTO := -fno-lto
ifeq ($(SAN),1)
  LTO :=
  NO_LTO :=
endif
LTO_OBJ = $(call obj,$(LIB_SRC) $(addprefix src/tools/,$(addsuffix .c,$(TOOLS))))

$(B)/obj/%.o: %.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) CC $<
	$(Q)$(CC) $(STD) $(OPT) $(if $(filter $@,$(LTO_OBJ)),$(LTO)) $(WARN) $(SANFLAGS) $(CPPFLAGS) $(PKG_CFLAGS) $(DEPFLAGS) -c $< -o $@

# C++ only where a benchmark's peer is a C++ library (tests/bench/*.cc).
CXX_WARN := -Wall -Wextra -Werror -Wshadow -Wpointer-arith -Wformat=2 -Wundef
$(B)/obj/%.o: %.cc | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) CXX $<
	$(Q)$(CXX) -std=c++17 $(OPT) $(CXX_WARN) $(SANFLAGS) $(CPPFLAGS) $(BOX2D_CFLAGS) $(DEPFLAGS) -c $< -o $@

# One archive a library, of its folder's objects.  An archive with no
# members is still a valid library to link against.
define lib_rule
$(call lib_file,$(1)): $(call obj,$(call lib_src,$(1))) $(call gen_obj,$(LIB_GEN_$(1))) | $(B)/obj/empty.o
	@mkdir -p $$(@D)
	@rm -f $$@
	$$(say) AR $$@
	$$(Q)$$(AR) rcs $$@ $$(filter %.o,$$^) $$(if $$(filter %.o,$$^),,$(B)/obj/empty.o)
endef
$(foreach l,$(LIBS),$(eval $(call lib_rule,$(l))))

$(B)/obj/gen/%.o: $(B)/gen/%.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) CC $<
	$(Q)$(CC) $(HOST_STD) $(OPT) $(WARN) $(SANFLAGS) $(CPPFLAGS) -c $< -o $@

# The page as bytes, with tools every machine has (od and awk): one
# array, its length beside it.
$(B)/gen/view_page.c: src/tools/view/view.html
	@mkdir -p $(@D)
	$(say) EMBED $<
	$(Q)od -An -v -tx1 $< | awk 'BEGIN { print "/* generated from src/tools/view/view.html by the Makefile: do not edit */"; \
	    print "#include \"tools/view/view.h\""; print "const unsigned char view_page_html[] = {" } \
	  { line = ""; for (i = 1; i <= NF; i++) { line = line "0x" $$i ","; n++ } print line } \
	  END { print "0x00 };"; print "const size_t view_page_html_len = " n ";" }' >$@.tmp && mv $@.tmp $@

$(B)/obj/empty.o: | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(Q)echo 'typedef int navbot_empty_unit;' | $(CC) -x c -c - -o $@

# --as-needed: a program records only the shared libraries it calls.
LDFLAGS_ALL := -Wl,--as-needed
pkg_libs = $(if $(strip $(1)),$(shell $(PKG_CONFIG) --libs $(1)))

# A program links its own libraries (TOOL_USES, less TOOL_LOADS) and their
# packages only: botmon and mapedit neither link libccd nor OSMesa, botsim
# neither cairo nor OSMesa nor FFmpeg (its plugins do), and no program
# links cmocka.
define tool_rule
$(B)/bin/$(1): $(B)/obj/src/tools/$(1).o $(foreach l,$(call tool_libs,$(1)),$(call lib_file,$(l))) $(SAN_OBJ) $(TOOL_DEPS_$(1))
	@mkdir -p $$(@D)
	$$(say) LINK $$@
	$$(Q)$$(CC) $$(OPT) $$(or $$(TOOL_LTO_$(1)),$$(NO_LTO)) $$(SANFLAGS) $(LDFLAGS_ALL) $(TOOL_LDFLAGS_$(1)) $$(filter %.o %.a,$$^) $$(call pkg_libs,$(call tool_pkgs,$(1)) $(TOOL_PKG_$(1))) -lm -o $$@
endef
$(foreach t,$(TOOLS),$(eval $(call tool_rule,$(t))))

# The names robot_api.h declares, as a linker dynamic list.
$(B)/robot_api.dynlist: include/robot_api.h | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(Q){ echo '{'; sed -n 's/^[a-z_0-9 ]*[ *]\([A-Z][A-Za-z0-9]*\)(.*;.*/  \1;/p' $<; echo '};'; } > $@

# The AIs botsim offers by name: the topological AI (src/ai) and each
# example (src/ai/examples/NAME/), built as shared objects into
# $(B)/lib/navbot/ai/NAME.so (installed as PREFIX/lib/navbot/ai/) and
# loaded by the same path as a user's AI.  Their objects are compiled
# again position-independent, with the portable code's flags.
AI_EXAMPLES := $(notdir $(patsubst %/,%,$(wildcard src/ai/examples/*/)))
BUILTIN_AIS := topo $(AI_EXAMPLES)
AI_SO := $(foreach a,$(BUILTIN_AIS),$(B)/lib/navbot/ai/$(a).so)
ai_so_src = $(if $(filter topo,$(1)),$(call lib_src,ai),$(wildcard src/ai/examples/$(1)/*.c))
pic = $(patsubst %.c,$(B)/pic/%.o,$(1))
$(B)/pic/%.o: %.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) CC $<
	$(Q)$(CC) $(PORT_STD) $(PORT_WARN) -fPIC $(OPT) $(WARN) $(SANFLAGS) -Iinclude -I$(<D) $(DEPFLAGS) -c $< -o $@
define ai_so_rule
$(B)/lib/navbot/ai/$(1).so: $(call pic,$(call ai_so_src,$(1)))
	@mkdir -p $$(@D)
	$$(say) LINK $$@
	$$(Q)$$(CC) -shared $$(OPT) $$^ -o $$@
endef
$(foreach a,$(BUILTIN_AIS),$(eval $(call ai_so_rule,$(a))))
-include $(patsubst %.o,%.d,$(call pic,$(foreach a,$(BUILTIN_AIS),$(call ai_so_src,$(a)))))

# ---------------------------------------------------------------------------
# Plugins (src/sim/run/plugin.h; docs/build.md): what botsim loads with
# dlopen only when a run asks for it, each $(B)/lib/navbot/NAME.so (PREFIX/
# lib/navbot/ installed, beside the AIs' ai/): some of a library's sources
# compiled again position-independent (into $(B)/plugin/) and linked with
# their own packages; a version script exports the plugin's table,
# NAME_plugin, and nothing else.  What the plugins call back into the
# program (the output writer, the map's bounds) every program that may
# load them exports: plugin_host.dynlist, the names the plugins' objects
# leave undefined that the host libraries define.
PLUGINS := draw render3d video view
PLUGIN_SRC_draw     := src/sim/draw/draw.c src/sim/draw/draw_png.c src/sim/draw/draw_plugin.c
PLUGIN_SRC_render3d := src/sim/draw/render3d.c src/sim/draw/draw_png.c src/sim/draw/render3d_plugin.c
PLUGIN_SRC_video    := src/sim/video/video.c src/sim/video/video_plugin.c
PLUGIN_SRC_view     := src/tools/view/view_http.c src/tools/view/view_hub.c src/tools/view/view_plugin.c $(LIB_GEN_view)
PLUGIN_PKG_draw     := cairo zlib
PLUGIN_PKG_render3d := osmesa zlib
PLUGIN_PKG_video    := libavformat libavcodec libswscale libavutil
PLUGIN_PKG_view     := libmicrohttpd
PLUGIN_SO := $(foreach p,$(PLUGINS),$(B)/lib/navbot/$(p).so)
plugin_obj = $(patsubst %.c,$(B)/plugin/%.o,$(PLUGIN_SRC_$(1)))
PLUGIN_OBJ := $(foreach p,$(PLUGINS),$(call plugin_obj,$(p)))
PLUGIN_HOST_LIBS = $(foreach l,$(filter-out $(TOOL_LOADS_botsim),$(HOST_LIBS)),$(call lib_file,$(l)))

$(B)/plugin/%.o: %.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) CC $<
	$(Q)$(CC) $(HOST_STD) -fPIC $(OPT) $(WARN) $(SANFLAGS) $(CPPFLAGS) $(PKG_CFLAGS) $(DEPFLAGS) -c $< -o $@

define plugin_rule
$(B)/lib/navbot/$(1).so: $(call plugin_obj,$(1))
	@mkdir -p $$(@D)
	$$(say) LINK $$@
	$$(Q)echo '{ global: $(1)_plugin; local: *; };' >$$@.ver
	$$(Q)$$(CC) -shared $$(OPT) $$(SANFLAGS) $(LDFLAGS_ALL) -Wl,--version-script=$$@.ver $$^ \
	  $$(call pkg_libs,$(PLUGIN_PKG_$(1))) -lm -o $$@
	@rm -f $$@.ver
endef
$(foreach p,$(PLUGINS),$(eval $(call plugin_rule,$(p))))
-include $(PLUGIN_OBJ:.o=.d)

$(B)/plugin_host.dynlist: $(PLUGIN_OBJ) $(PLUGIN_HOST_LIBS)
	@mkdir -p $(@D)
	$(Q)nm -g --defined-only $(PLUGIN_HOST_LIBS) | awk 'NF == 3 { print $$3 }' | LC_ALL=C sort -u >$@.defs
	$(Q)nm -u $(PLUGIN_OBJ) | awk '$$1 == "U" { print $$2 }' | LC_ALL=C sort -u | LC_ALL=C comm -12 - $@.defs | \
	  awk 'BEGIN { print "{" } { print "  " $$1 ";" } END { print "};" }' >$@.tmp && mv $@.tmp $@
	@rm -f $@.defs

# Unit suites, benchmarks and fuzz replays link every host library (a test
# may reach into any layer); AI suites link the cmocka mock of robot_api.h
# and libai alone.
HOST_LIB_FILES := $(foreach l,$(HOST_LIBS),$(call lib_file,$(l)))
HOST_LDLIBS = $(call pkg_libs,$(call pkgs_for,run)) -lm
unit_lib = $(word 2,$(subst _, ,$(notdir $(1))))
MOCK_OBJ := $(call obj,$(MOCK_SRC))
# They export what the plugins call back, as botsim does, so that a
# session drawing through them (test_run_session's frames) finds it.
PLUGIN_HOST_LD := -Wl,--dynamic-list=$(B)/plugin_host.dynlist
$(B)/tests/%: $(B)/obj/tests/unit/%.o $(HOST_LIB_FILES) $(call lib_file,ai) $(MOCK_OBJ) $(SAN_OBJ) $(B)/plugin_host.dynlist
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(OPT) $(NO_LTO) $(SANFLAGS) $(PLUGIN_HOST_LD) $< $(SAN_OBJ) $(WRAP_$*) \
	  $(if $(filter ai,$(call unit_lib,$*)),$(MOCK_OBJ) $(call lib_file,ai),$(call lib_file,ai) $(HOST_LIB_FILES)) \
	  $(HOST_LDLIBS) $(CMOCKA_LIBS) -o $@

$(B)/bench/%: $(B)/obj/tests/bench/%.o $(HOST_LIB_FILES) $(call lib_file,ai) $(SAN_OBJ) $(B)/plugin_host.dynlist
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(if $(PEER_$*),$(CXX),$(CC)) $(OPT) $(NO_LTO) $(SANFLAGS) $(PLUGIN_HOST_LD) $< $(PEER_$*) $(WRAP_$*) $(SAN_OBJ) $(call lib_file,ai) $(HOST_LIB_FILES) \
	  $(PEER_LIBS_$*) $(HOST_LDLIBS) -o $@

# bench_qt casts its rays through Box2D too, in C++ (linked by g++).
PEER_bench_qt := $(B)/obj/tests/bench/bench_qt_box2d.o
PEER_LIBS_bench_qt = $(BOX2D_LIBS)
$(B)/bench/bench_qt: $(PEER_bench_qt)

# bench_sim times the simulator's subsystems through wrappers of its own.
WRAP_bench_sim := -Wl,--wrap=sim_drive_tick -Wl,--wrap=sim_collide_move -Wl,--wrap=sim_ir_tick -Wl,--wrap=sim_sonar_tick
# test_run_session makes the collision cache's tree query fail.
WRAP_test_run_session := -Wl,--wrap=qt_candidates
# The sonar suites see what the firmware passes the shared classifier.
WRAP_test_os_sonar := -Wl,--wrap=pathway_classify
WRAP_test_os_e2e := -Wl,--wrap=pathway_classify

# Fuzz targets: the same source is linked with a small main that replays
# files (gcc, for `make test`) or with libFuzzer (clang, for `make fuzz`).
$(B)/fuzz-replay/%: $(B)/obj/tests/fuzz/%.o $(B)/obj/tests/fuzz/replay_main.o $(SAN_OBJ) $(HOST_LIB_FILES)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(OPT) $(NO_LTO) $(SANFLAGS) $(filter %.o,$^) $(HOST_LIB_FILES) $(HOST_LDLIBS) -o $@

FUZZ_CC ?= clang
FUZZ_FLAGS := -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -O1 -g
FUZZ_LIB_SRC = $(foreach l,$(HOST_LIBS),$(call lib_src,$(l)) $(LIB_GEN_$(l)))
$(BUILD)/fuzz/%: tests/fuzz/%.c $(FUZZ_LIB_SRC) tests/san_hooks.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) FUZZ $@
	$(Q)$(FUZZ_CC) -std=c11 -D_POSIX_C_SOURCE=200809L $(FUZZ_FLAGS) $(CPPFLAGS) $(PKG_CFLAGS) \
	  $< $(FUZZ_LIB_SRC) tests/san_hooks.c $(HOST_LDLIBS) -o $@

-include $(ALL_OBJ:.o=.d) $(BENCH_CXX_SRC:%.cc=$(B)/obj/%.d)

# ---------------------------------------------------------------------------
# Top-level targets

.PHONY: all build demo test unit scenarios bench portcheck fuzz clean
all: build

build: $(ALL_LIBS) $(BINS) $(AI_SO) $(PLUGIN_SO) $(UNITS) $(BENCHES) $(REPLAYS)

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
RUN_TESTS = NAVBOT_BIN=$(abspath $(B)/bin) NAVBOT_TESTS=$(abspath $(B)/tests) sh tests/run.sh

.PHONY: san-build san-units
san-build: | $(BUILD)/.deps-ok
	+$(Q)$(MAKE) --no-print-directory SAN=1 san-units
san-units: $(UNITS) $(REPLAYS) $(BINS) $(AI_SO) $(PLUGIN_SO)

test: build $(PORT_OBJ) $(if $(SAN_PASS),san-build)
	@$(PORTCHECK)
	@$(RUN_TESTS) $(UNITS) $(REPLAYS) $(SCENARIOS) $(SAN_PASS)

unit: $(UNITS) $(PLUGIN_SO)
	@$(RUN_TESTS) $(UNITS)

scenarios: $(BINS) $(ALL_LIBS) $(AI_SO) $(PLUGIN_SO)
	@$(RUN_TESTS) $(SCENARIOS)

bench: all $(PORT_OBJ)
	@NAVBOT_BIN=$(abspath $(B)/bin) sh tests/bench.sh $(BENCHES)
	@echo "== bench_view (botsim with the live view: tests/bench_view.sh)"
	@NAVBOT_BIN=$(abspath $(B)/bin) sh tests/bench_view.sh
	@echo "== firmware sizes (make portcheck, make firmware-size)"
	@$(PORTCHECK)
	@$(FW_SIZE_REPORT)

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
# portcheck: the code that goes on the robot (src/ai, src/api and
# src/api/link, src/os and the C167 port) through avr-gcc, a compiler with
# 16-bit int and no FPU.  It fails on any warning, on any floating-point
# helper call (__addsf3 and friends), and on malloc/free or stdio, then
# reports code and data sizes.
$(BUILD)/avr/%.o: %.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) AVRCC $<
	$(Q)$(AVR_CC) $(AVR_FLAGS) -MMD -MP -c $< -o $@
ifdef AI_PORT_B
$(AI_PORT_B)/%.o: $(AI_DIR)/%.c | $(BUILD)/.deps-ok
	@mkdir -p $(@D)
	$(say) AVRCC $<
	$(Q)$(AVR_CC) $(AVR_FLAGS) -I$(AI_DIR) -MMD -MP -c $< -o $@
-include $(wildcard $(AI_PORT_B)/*.d)
endif
-include $(wildcard $(BUILD)/avr/src/*/*.d $(BUILD)/avr/src/*/*/*.d $(BUILD)/avr/src/*/*/*/*.d)

# `make portcheck AI=DIR`: the same for an AI of your own (docs/your-ai.md).
portcheck: $(PORT_OBJ)
	@$(PORTCHECK)

clean:
	rm -rf $(BUILD) out

# ---------------------------------------------------------------------------
# Firmware (issue 5): the C167 build of the robot, and its size.
#
#   make firmware FW_CC=driver [AI=DIR]
#                                build $(BUILD)/firmware/navbot.elf with a
#                                C166 compiler driver that takes sources,
#                                -D/-I and -o in one command (TASKING's
#                                cc166 control program); FW_CFLAGS and
#                                FW_LDFLAGS are its flags, FW_SIZE_TOOL a
#                                size program to run on the image.  Only
#                                compilers c167_port.h has interrupt syntax
#                                for are accepted (Keil C166, TASKING); any
#                                other stops at an #error there, because
#                                its image would take no interrupts.  Keil
#                                compiles file by file (C166, L166): use
#                                its project with these sources and
#                                -DOS_PORT_C167 (docs/firmware.md)
#   make firmware-size           code and RAM of the firmware image (the AI,
#                                src/api and src/os) from the portcheck
#                                objects, against the evaluation board
#
# No C166 toolchain exists here, so `make firmware` without one stops with
# a message instead of pretending.
FW_DIR := $(BUILD)/firmware
FW_CC ?=
FW_SIZE_TOOL ?=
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
	$(Q)$(FW_CC) $(FW_CFLAGS) -DOS_PORT_C167 -Iinclude -Isrc -I$(AI_DIR) $(FW_SRC) $(FW_LDFLAGS) -o $(FW_DIR)/navbot.elf
	$(Q)if [ -n "$(FW_SIZE_TOOL)" ]; then $(FW_SIZE_TOOL) $(FW_DIR)/navbot.elf; fi

# avr-gcc (16-bit int and pointers, like the C167 in its small and medium
# memory models) stands in for the C166 compiler here; its code density is
# not the C167's, so these are estimates.  Const tables count as flash, as
# they are placed in ROM on the C167; the stack is not included.
FW_SIZE_REPORT = avr-size -t $(PORT_OBJ) | awk -v flash=$(FW_FLASH) -v ram=$(FW_RAM) 'END { \
	  printf "firmware (avr-gcc proxy): flash %d B of %d (%.1f%%), RAM %d B of %d (%.1f%%)\n", \
	    $$1 + $$2, flash, 100 * ($$1 + $$2) / flash, $$2 + $$3, ram, 100 * ($$2 + $$3) / ram }'

firmware-size: $(PORT_OBJ)
	@$(FW_SIZE_REPORT)

# ---------------------------------------------------------------------------
# Install (docs/your-ai.md, docs/build.md): the programs, navbot's two
# headers (what an AI of one's own is written against), the built-in AIs,
# botsim's plugins (draw.so, render3d.so, video.so, view.so in PREFIX/lib/navbot),
# the robot and beam models with the maps (found by the installed botsim
# without --robot), the example AIs' sources to copy, and navbot.pc for
# `pkg-config --cflags navbot`.  `make uninstall` removes exactly these.
PREFIX ?= /usr/local
DESTDIR ?=
I_BIN := $(DESTDIR)$(PREFIX)/bin
I_INC := $(DESTDIR)$(PREFIX)/include/navbot
I_AI := $(DESTDIR)$(PREFIX)/lib/navbot/ai
I_PLUGIN := $(DESTDIR)$(PREFIX)/lib/navbot
I_PC := $(DESTDIR)$(PREFIX)/lib/pkgconfig
I_SHARE := $(DESTDIR)$(PREFIX)/share/navbot
INSTALL_MAPS := $(wildcard maps/*.map maps/*.truth maps/*.commands maps/floors/*)
INSTALL_EXAMPLES := $(wildcard src/ai/examples/*/*)
INSTALL_FILES = $(addprefix $(I_BIN)/,$(TOOLS)) $(I_INC)/robot_api.h $(I_INC)/robot_ai.h \
  $(addprefix $(I_AI)/,$(addsuffix .so,$(BUILTIN_AIS))) $(addprefix $(I_PLUGIN)/,$(addsuffix .so,$(PLUGINS))) $(I_PC)/navbot.pc \
  $(patsubst maps/%,$(I_SHARE)/maps/%,$(INSTALL_MAPS)) \
  $(patsubst src/ai/examples/%,$(I_SHARE)/examples/%,$(INSTALL_EXAMPLES))

# navbot.pc: an AI links nothing (the body that loads or links it provides
# robot_api.h), so it gives only the headers' folder:
#   cc -std=c99 -shared -fPIC $(pkg-config --cflags navbot) myai.c -o myai.so
define NAVBOT_PC
prefix=$(PREFIX)
includedir=$${prefix}/include/navbot
aidir=$${prefix}/lib/navbot/ai
datadir=$${prefix}/share/navbot

Name: navbot
Description: robot_api.h and robot_ai.h, to write an AI for the navbot robot, its simulator and its firmware
Version: $(NAVBOT_VERSION)
Cflags: -I$${includedir}
endef
export NAVBOT_PC

.PHONY: install uninstall
install: $(BINS) $(AI_SO) $(PLUGIN_SO)
	@mkdir -p $(I_BIN) $(I_INC) $(I_AI) $(I_PC) $(I_SHARE)/maps/floors
	$(Q)for t in $(TOOLS); do install -m 755 $(B)/bin/$$t $(I_BIN)/$$t; done
	$(Q)install -m 644 include/robot_api.h include/robot_ai.h $(I_INC)/
	$(Q)for a in $(BUILTIN_AIS); do install -m 644 $(B)/lib/navbot/ai/$$a.so $(I_AI)/$$a.so; done
	$(Q)for p in $(PLUGINS); do install -m 644 $(B)/lib/navbot/$$p.so $(I_PLUGIN)/$$p.so; done
	$(Q)for f in $(INSTALL_MAPS); do install -m 644 $$f $(I_SHARE)/$$f; done
	$(Q)for f in $(INSTALL_EXAMPLES); do d=$(I_SHARE)/examples/$${f#src/ai/examples/}; \
	  mkdir -p $$(dirname $$d); install -m 644 $$f $$d; done
	$(Q)printf '%s\n' "$$NAVBOT_PC" > $(I_PC)/navbot.pc
	@echo "install: navbot under $(DESTDIR)$(PREFIX) (pkg-config --cflags navbot; botsim --ai FILE.c)"

uninstall:
	$(Q)rm -f $(INSTALL_FILES)
	$(Q)for d in $(I_SHARE)/examples/* $(I_SHARE)/examples $(I_SHARE)/maps/floors $(I_SHARE)/maps $(I_SHARE) \
	  $(I_AI) $(DESTDIR)$(PREFIX)/lib/navbot $(I_INC); do [ -d $$d ] && rmdir $$d 2>/dev/null; done; true
	@echo "uninstall: navbot removed from $(DESTDIR)$(PREFIX)"

