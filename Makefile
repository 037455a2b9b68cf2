# HIDI engine build.
#   make            full build: lib/lib{core,nn,gp,diffusion,rl,env}.a, bin/*, bin/tests/*
#   make test       build and run every test binary; ends with "N passed, N failed"
#   make EMBED=1    constrained build of core nn gp diffusion: no OpenMP, no MuJoCo,
#                   -Os, no exceptions/RTTI; outputs under lib/embed and bin/embed
#   make bench      build bin/bench
#   make sanitize   the tests and the programs they run (bin/train, bin/envs) built with
#                   AddressSanitizer and UndefinedBehaviorSanitizer (-O1) under build/sanitize,
#                   lib/sanitize and bin/sanitize, then the suite run from build/sanitize/root, whose
#                   bin/ is bin/sanitize, so tests that run "bin/train" run the sanitized one
# Each layer is a folder whose *.cpp files make one static library; tests/test_*.cpp are one
# binary each, apps/*.cpp one program each in bin/, bench/*.cpp together make bin/bench.

CXX      ?= g++
CXXSTD   := -std=c++17 -ffp-contract=off -fno-math-errno
WARN     := -Wall -Wextra -Wno-unused-parameter
INCLUDES := -I.

ifeq ($(EMBED),1)
  BUILD    := build/embed
  LIBDIR   := lib/embed
  BINDIR   := bin/embed
  LAYERS   := core nn gp diffusion
  CXXFLAGS := $(CXXSTD) $(WARN) -Wno-unknown-pragmas -Os -fno-exceptions -fno-rtti $(INCLUDES) -DHIDI_EMBED=1
  LDLIBS   := -lm
else ifeq ($(SANITIZE),1)
  SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer
  BUILD    := build/sanitize
  LIBDIR   := lib/sanitize
  BINDIR   := bin/sanitize
  LAYERS   := core nn gp diffusion env rl
  CXXFLAGS := $(CXXSTD) $(WARN) -O1 -g -fopenmp $(SANFLAGS) $(INCLUDES)
  LDLIBS   := -lmujoco -fopenmp -lm $(SANFLAGS)
else
  BUILD    := build/full
  LIBDIR   := lib
  BINDIR   := bin
  LAYERS   := core nn gp diffusion env rl
  CXXFLAGS := $(CXXSTD) $(WARN) -O3 -g -fopenmp $(INCLUDES)
  LDLIBS   := -lmujoco -fopenmp -lm
endif
CXXFLAGS += $(EXTRA_CXXFLAGS)

# libraries: one per layer folder that has sources, linked top layer first
layer_srcs = $(wildcard $(1)/*.cpp)
LIBS_PRESENT := $(foreach L,$(LAYERS),$(if $(call layer_srcs,$(L)),$(L)))
LIB_FILES    := $(foreach L,$(LIBS_PRESENT),$(LIBDIR)/lib$(L).a)
LINK_LIBS    := $(foreach L,$(shell echo $(LIBS_PRESENT) | tr ' ' '\n' | tac),$(LIBDIR)/lib$(L).a)

obj = $(patsubst %.cpp,$(BUILD)/%.o,$(1))

ifeq ($(EMBED),1)
  TEST_SRCS := $(wildcard tests/embed_*.cpp)
  APP_SRCS  :=
  BENCH_SRCS :=
else
  TEST_SRCS := $(wildcard tests/test_*.cpp)
  APP_SRCS  := $(wildcard apps/*.cpp)
  BENCH_SRCS := $(wildcard bench/*.cpp)
endif
TEST_BINS  := $(patsubst tests/%.cpp,$(BINDIR)/tests/%,$(TEST_SRCS))
APP_BINS   := $(patsubst apps/%.cpp,$(BINDIR)/%,$(APP_SRCS))
BENCH_BIN  := $(if $(BENCH_SRCS),$(BINDIR)/bench)

.PHONY: all libs tests bench test embed sanitize sanitize-build clean
# keep object files of test and program binaries (they are not intermediates to delete)
.SECONDARY:
all: libs $(APP_BINS) $(BENCH_BIN) $(TEST_BINS)
libs: $(LIB_FILES)
tests: $(TEST_BINS)
bench: $(BENCH_BIN)

$(BUILD)/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -MMD -MP -c $< -o $@

define lib_rule
$(LIBDIR)/lib$(1).a: $(call obj,$(call layer_srcs,$(1)))
	@mkdir -p $$(dir $$@)
	@rm -f $$@
	ar rcs $$@ $$^
endef
$(foreach L,$(LIBS_PRESENT),$(eval $(call lib_rule,$(L))))

$(BINDIR)/tests/%: $(BUILD)/tests/%.o $(LIB_FILES)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $< $(LINK_LIBS) $(LDLIBS) -o $@

$(BINDIR)/%: $(BUILD)/apps/%.o $(LIB_FILES)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $< $(LINK_LIBS) $(LDLIBS) -o $@

$(BENCH_BIN): $(call obj,$(BENCH_SRCS)) $(LIB_FILES)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $(call obj,$(BENCH_SRCS)) $(LINK_LIBS) $(LDLIBS) -o $@

# the constrained build, made by a recursive call so both builds share one Makefile
embed:
	$(MAKE) EMBED=1 all

test: all embed
	@sh tests/run_all.sh

# the sanitized build: the tests and the three programs they run, nothing else
sanitize-build: $(TEST_BINS) $(BINDIR)/train $(BINDIR)/envs $(BINDIR)/waypoints

SAN_ROOT := build/sanitize/root
sanitize:
	$(MAKE) SANITIZE=1 sanitize-build
	@mkdir -p $(SAN_ROOT)
	@ln -sfn ../../../bin/sanitize $(SAN_ROOT)/bin
	@ln -sfn ../../../tests $(SAN_ROOT)/tests
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	    sh $(SAN_ROOT)/tests/run_all.sh

clean:
	rm -rf build lib bin

-include $(shell find build -name '*.d' 2>/dev/null)
