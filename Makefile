# molmorph — one non-recursive Makefile.
#
#   make            build bin/molmorph
#   make deps       install the Debian packages the build and tests need
#   make test       build and run every test (SAN=1: with ASan + UBSan)
#   make demo       build the demo molecules and run the main commands on them
#   make data       rebuild data/ from idealized geometry
#   make bench      run the benchmarks under tests/bench/
#   make fuzz       build the libFuzzer targets (FUZZ_SECONDS=N to run them)

SAN ?=
BUILD := build$(if $(SAN),-san)
BINDIR := $(if $(SAN),$(BUILD)/bin,bin)
MOLMORPH := $(BINDIR)/molmorph

CC := gcc
CXX := g++
WARN := -Wall -Wextra -Wshadow
comma := ,
SANFLAGS := $(if $(SAN),-fsanitize=address$(comma)undefined -fno-omit-frame-pointer)
OPT := $(if $(SAN),-O1,-O2)
CPPFLAGS := -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -MMD -MP
CFLAGS := -std=c11 $(OPT) -g $(WARN) -Wstrict-prototypes -fopenmp -fPIC $(SANFLAGS)
CXXFLAGS := -std=c++17 $(OPT) -g $(WARN) -fopenmp -fPIC $(SANFLAGS) \
            -I/usr/include/vtk-9.1 -DCGAL_DISABLE_ROUNDING_MATH_CHECK
LDFLAGS := -fopenmp $(SANFLAGS) -Wl,--as-needed

VTK_LIBS := $(patsubst %,-lvtk%-9.1,RenderingOpenGL2 DomainsChemistryOpenGL2 \
  DomainsChemistry RenderingCore RenderingUI RenderingFreeType RenderingContext2D \
  RenderingContextOpenGL2 ChartsCore ViewsContext2D ViewsCore InteractionStyle \
  InteractionWidgets FiltersSources FiltersGeneral FiltersCore CommonExecutionModel \
  CommonDataModel CommonMath CommonTransforms CommonColor CommonMisc CommonCore \
  CommonSystem IOImage ImagingCore sys)
CORE_LIBS := -ljansson -lz -lgmp -lmpfr -lm -lpthread -ldl
VIZ_LIBS := $(VTK_LIBS) -lOpenImageIO -lOpenImageIO_Util -lX11

# The rendering commands and the VTK/OpenImageIO adapters form a plugin,
# $(BINDIR)/molmorph-viz.so, loaded only by render, view and plot: linked
# into the executable, VTK's 300-odd shared objects would cost every
# command half a second at start-up.  The executable exports its own
# functions (-rdynamic, whole archive) for the plugin to call.
PLUGIN_CLI := molmorph/cmd_render.c molmorph/cmd_view.c molmorph/cmd_plot.c \
  molmorph/render_scene.c molmorph/viz_entry.c
LIB_C := $(wildcard core/*.c formats/*.c)
LIB_CXX := $(wildcard core/*.cpp)
VIZ_SRC := $(wildcard viz/*.c viz/*.cpp)
CLI_C := $(filter-out $(PLUGIN_CLI),$(wildcard molmorph/*.c))
LIB_OBJ := $(LIB_C:%.c=$(BUILD)/%.o) $(LIB_CXX:%.cpp=$(BUILD)/%.o)
VIZ_OBJ := $(patsubst %,$(BUILD)/%.o,$(basename $(VIZ_SRC)))
CLI_OBJ := $(CLI_C:%.c=$(BUILD)/%.o)
PLUGIN_OBJ := $(PLUGIN_CLI:%.c=$(BUILD)/%.o)
LIB := $(BUILD)/libmolmorph.a
VIZLIB := $(BUILD)/libmolmorph-viz.a
PLUGIN := $(BINDIR)/molmorph-viz.so

TEST_C := $(wildcard tests/test_*.c)
TEST_BIN := $(TEST_C:tests/%.c=$(BUILD)/tests/%)
TOOL_C := $(wildcard tests/tools/*.c)
TOOL_BIN := $(TOOL_C:tests/tools/%.c=$(BUILD)/tools/%)

DEB_BUILD := gcc g++ make libcgal-dev libgmp-dev libmpfr-dev libvtk9-dev \
  libopenimageio-dev openimageio-tools zlib1g-dev libjansson-dev xvfb xauth
DEB_TEST := time python3-gudhi python3-scipy python3-numpy python3-gemmi python3-mdanalysis python3-biopython pymol openbabel
DEB_FUZZ := clang libclang-rt-14-dev

.PHONY: all deps test demo data bench fuzz clean
all: $(MOLMORPH) $(PLUGIN)

$(MOLMORPH): $(CLI_OBJ) $(LIB)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -rdynamic -o $@ $(CLI_OBJ) -Wl,--whole-archive $(LIB) \
	  -Wl,--no-whole-archive $(CORE_LIBS)

$(PLUGIN): $(PLUGIN_OBJ) $(VIZLIB)
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -shared -Wl,-Bsymbolic -o $@ $(PLUGIN_OBJ) -Wl,--whole-archive $(VIZLIB) \
	  -Wl,--no-whole-archive $(VIZ_LIBS)

$(LIB): $(LIB_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	ar rcs $@ $(LIB_OBJ)

$(VIZLIB): $(VIZ_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	ar rcs $@ $(VIZ_OBJ)

$(BUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

$(BUILD)/%.o: %.cpp
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@ $<

$(BUILD)/tests/%: tests/%.c $(LIB) $(VIZLIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@.o $<
	$(CXX) $(LDFLAGS) -o $@ $@.o $(VIZLIB) $(LIB) $(VIZ_LIBS) $(CORE_LIBS)

# The fault-injection test (tests/test_faults.c) counts and fails the
# allocations of our own objects: the link redirects their allocator calls
# to the wrappers of tests/faults/faults.cpp.
FAULT_WRAP := malloc calloc realloc strdup _Znwm _Znam
$(BUILD)/tests/test_faults: tests/test_faults.c tests/faults/faults.cpp $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@.o $<
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@-wrap.o tests/faults/faults.cpp
	$(CXX) $(LDFLAGS) $(FAULT_WRAP:%=-Wl,--wrap=%) -o $@ $@.o $@-wrap.o $(LIB) $(CORE_LIBS)

$(BUILD)/tools/%: tests/tools/%.c $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@.o $<
	$(CXX) $(LDFLAGS) -o $@ $@.o $(LIB) $(CORE_LIBS)

deps:
	@sh tests/deps.sh $(DEB_BUILD) $(DEB_TEST)

test: deps $(MOLMORPH) $(PLUGIN) $(TEST_BIN) $(TOOL_BIN)
	@sh tests/run.sh $(BUILD) $(MOLMORPH)

data: deps $(MOLMORPH)
	$(MOLMORPH) build-demo data

demo: deps $(MOLMORPH) $(PLUGIN)
	@sh data/demo.sh $(MOLMORPH)

bench: deps $(MOLMORPH) $(PLUGIN) $(TOOL_BIN)
	@for b in tests/bench/*.sh; do sh $$b $(MOLMORPH) $(BUILD) || exit 1; done

FUZZ_SECONDS ?= 0
fuzz: $(LIB_C)
	@sh tests/deps.sh $(DEB_FUZZ)
	@sh tests/fuzz/build.sh $(FUZZ_SECONDS)

clean:
	rm -rf build build-san bin

-include $(shell find build build-san -name '*.d' 2>/dev/null)
