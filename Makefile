# molmorph — one non-recursive Makefile.
#
#   make            build bin/molmorph
#   make deps       install the Debian packages the build and tests need
#   make test       build and run every test (SAN=1: with ASan + UBSan)
#   make demo       build the demo molecules and run the main commands on them
#   make data       rebuild data/ from idealized geometry
#   make bench      run the benchmarks under tests/bench/
#   make fuzz       build the libFuzzer targets (FUZZ_SECONDS=N to run them)
#   make install    PREFIX=/usr/local DESTDIR= : binary, plugin, library, headers,
#                   molmorph.pc, man page, Python package (make uninstall removes them)
#   make python     the Python package in build/python (PYTHONPATH=build/python)

SAN ?=
# MPI=1: also $(BINDIR)/molmorph-mpi, whose `mpirun -np N molmorph-mpi
# track` splits the frames across ranks (molmorph/mpi_track.c, Open MPI);
# it shares every other object with $(MOLMORPH), which keeps every run
# serial (molmorph/mpi_none.c).
MPI ?=
BUILD := build$(if $(SAN),-san)
BINDIR := $(if $(SAN),$(BUILD)/bin,bin)
MOLMORPH := $(BINDIR)/molmorph
MPI_BIN := $(BINDIR)/molmorph-mpi

CC := gcc
CXX := g++
WARN := -Wall -Wextra -Wshadow
comma := ,
SANFLAGS := $(if $(SAN),-fsanitize=address$(comma)undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
OPT := $(if $(SAN),-O1,-O2)
CPPFLAGS := -I. -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -MMD -MP
VISIBILITY := -fvisibility=hidden
CFLAGS := -std=c11 $(OPT) -g $(WARN) -Wstrict-prototypes -fopenmp -fPIC $(VISIBILITY) $(SANFLAGS)
CXXFLAGS := -std=c++17 $(OPT) -g $(WARN) -fopenmp -fPIC $(VISIBILITY) -fvisibility-inlines-hidden \
            $(SANFLAGS) \
            -I/usr/include/vtk-9.1 -DCGAL_DISABLE_ROUNDING_MATH_CHECK
LDFLAGS := -fopenmp $(SANFLAGS) -Wl,--as-needed

VTK_LIBS := $(patsubst %,-lvtk%-9.1,RenderingOpenGL2 DomainsChemistryOpenGL2 \
  DomainsChemistry RenderingCore RenderingUI RenderingFreeType RenderingContext2D \
  RenderingContextOpenGL2 ChartsCore ViewsContext2D ViewsCore InteractionStyle \
  InteractionWidgets FiltersSources FiltersGeneral FiltersCore CommonExecutionModel \
  CommonDataModel CommonMath CommonTransforms CommonColor CommonMisc CommonCore \
  CommonSystem IOImage ImagingCore IOExportGL2PS IOExport RenderingGL2PSOpenGL2 sys)
CORE_LIBS := -ljansson -lz -lgmp -lmpfr -ltbb -ltbbmalloc -lm -lpthread -ldl
VIZ_LIBS := $(VTK_LIBS) -lOpenImageIO -lOpenImageIO_Util -lavformat -lavcodec -lswscale -lavutil -lX11

# Install locations (GNU names; BINDIR above is the build tree's).
PREFIX ?= /usr/local
DESTDIR ?=
bindir ?= $(PREFIX)/bin
libdir ?= $(PREFIX)/lib
includedir ?= $(PREFIX)/include
mandir ?= $(PREFIX)/share/man
pkglibdir ?= $(libdir)/molmorph
pkgconfigdir ?= $(libdir)/pkgconfig
relpath = $(shell realpath -m --relative-to=$(1) $(2))

# The library's version comes from core/version.h.
version_of = $(shell sed -n 's/^\#define MM_VERSION_$(1) \([0-9]*\)$$/\1/p' core/version.h)
VERSION := $(call version_of,MAJOR).$(call version_of,MINOR).$(call version_of,PATCH)
SONAME := libmolmorph.so.$(call version_of,MAJOR)
SHLIB := $(BUILD)/libmolmorph.so.$(VERSION)
SHLIB_LINKS := $(BUILD)/$(SONAME) $(BUILD)/libmolmorph.so
# The public headers: core/molmorph.h and what it includes.
PUBLIC_H := $(shell sed -n 's/^\#include "\(.*\)"/\1/p' core/molmorph.h)
# Both shared objects export only what MM_API marks (core/api.h): hidden
# visibility for everything, and a version script for the template
# instantiations of CGAL and the standard library that stay visible.
EXPORTS := -Wl,--version-script=core/molmorph.map -Wl,--exclude-libs,ALL -Wl,--no-undefined
# The executable and the plugin find libmolmorph.so.N by a relative rpath:
# the build tree's here, the installed tree's when make install relinks them.
RPATH_BUILD := -Wl,-rpath,'$$ORIGIN/$(call relpath,$(BINDIR),$(BUILD))'
RPATH_BIN := -Wl,-rpath,'$$ORIGIN/$(call relpath,$(bindir),$(libdir))'
RPATH_PLUGIN := -Wl,-rpath,'$$ORIGIN/$(call relpath,$(pkglibdir),$(libdir))'

# The rendering commands and the VTK/OpenImageIO adapters form a plugin,
# $(BINDIR)/molmorph-viz.so, loaded only by render, view and plot: linked
# into the executable, VTK's 300-odd shared objects would cost every
# command half a second at start-up.  The plugin links libmolmorph.so and
# its own copy of the stateless CLI helpers it uses (PLUGIN_SHARED_CLI), so
# it works in any process that dlopens it; the output registry
# (molmorph/cli_out.c) stays in the executable, which hands its hooks to
# the plugin's commands.  Installed, the plugin lives in $(pkglibdir).
PLUGIN_CLI := molmorph/cmd_render.c molmorph/cmd_view.c molmorph/cmd_plot.c \
  molmorph/render_scene.c molmorph/viz_entry.c
PLUGIN_SHARED_CLI := molmorph/cli.c
LIB_C := $(wildcard core/*.c formats/*.c)
LIB_CXX := $(wildcard core/*.cpp formats/*.cpp)
VIZ_SRC := $(wildcard viz/*.c viz/*.cpp)
CLI_C := $(filter-out $(PLUGIN_CLI) molmorph/mpi_track.c,$(wildcard molmorph/*.c))
LIB_OBJ := $(LIB_C:%.c=$(BUILD)/%.o) $(LIB_CXX:%.cpp=$(BUILD)/%.o)
VIZ_OBJ := $(patsubst %,$(BUILD)/%.o,$(basename $(VIZ_SRC)))
CLI_OBJ := $(CLI_C:%.c=$(BUILD)/%.o)
MPI_OBJ := $(filter-out $(BUILD)/molmorph/mpi_none.o,$(CLI_OBJ)) $(BUILD)/molmorph/mpi_track.o
PLUGIN_OBJ := $(PLUGIN_CLI:%.c=$(BUILD)/%.o) $(PLUGIN_SHARED_CLI:%.c=$(BUILD)/%.o)
LIB := $(BUILD)/libmolmorph.a
VIZLIB := $(BUILD)/libmolmorph-viz.a
PLUGIN := $(BINDIR)/molmorph-viz.so
MANPAGE := $(BUILD)/molmorph.1

TEST_C := $(wildcard tests/test_*.c)
TEST_BIN := $(TEST_C:tests/%.c=$(BUILD)/tests/%)
TOOL_C := $(wildcard tests/tools/*.c)
TOOL_BIN := $(TOOL_C:tests/tools/%.c=$(BUILD)/tools/%)

DEB_BUILD := gcc g++ make python3-dev python3-numpy libcgal-dev libgmp-dev libmpfr-dev libtbb-dev libvtk9-dev \
  libopenimageio-dev openimageio-tools zlib1g-dev libjansson-dev xvfb xauth gemmi-dev tao-pegtl-dev \
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libopenmpi-dev
DEB_TEST := time pkg-config man-db groff-base python3-gudhi python3-scipy python3-numpy python3-gemmi python3-mdanalysis python3-matplotlib python3-dask python3-biopython pymol openbabel dssp ffmpeg openmpi-bin
DEB_FUZZ := clang libclang-rt-14-dev

.PHONY: all deps test demo data bench fuzz clean install uninstall python
all: $(MOLMORPH) $(PLUGIN) $(LIB) $(MANPAGE) $(if $(MPI),$(MPI_BIN))

# The link lines of the executable and the plugin; make install relinks
# them with the installed tree's rpath.
#   $(call LINK_BIN,OUT,OBJECTS,RPATH[,LIBS])   $(call LINK_PLUGIN,OUT,RPATH)
LINK_BIN = $(CC) $(LDFLAGS) -o $(1) $(2) $(SHLIB) $(3) -ljansson -lm -ldl $(4)
LINK_PLUGIN = $(CXX) $(LDFLAGS) -shared -Wl,-Bsymbolic $(EXPORTS) -o $(1) $(PLUGIN_OBJ) \
  $(VIZLIB) $(SHLIB) $(2) $(VIZ_LIBS) -ljansson -lm

$(MOLMORPH): $(CLI_OBJ) $(SHLIB_LINKS)
	@mkdir -p $(@D)
	$(call LINK_BIN,$@,$(CLI_OBJ),$(RPATH_BUILD))

$(PLUGIN): $(PLUGIN_OBJ) $(VIZLIB) $(SHLIB_LINKS) core/molmorph.map
	@mkdir -p $(@D)
	$(call LINK_PLUGIN,$@,$(RPATH_BUILD))

$(SHLIB): $(LIB_OBJ) core/molmorph.map
	@mkdir -p $(@D)
	$(CXX) $(LDFLAGS) -shared -Wl,-soname,$(SONAME) -Wl,-Bsymbolic $(EXPORTS) -o $@ \
	  $(LIB_OBJ) $(CORE_LIBS)

$(SHLIB_LINKS): $(SHLIB)
	ln -sf $(notdir $<) $@

# Open MPI's flags from its wrapper (mpicc), only for molmorph/mpi_track.c
# and the MPI executable's link (recursive variables: mpicc runs only when
# they are built).
MPI_CPPFLAGS = $(shell mpicc --showme:compile)
MPI_LIBS = $(shell mpicc --showme:link)
$(MPI_BIN): $(MPI_OBJ) $(SHLIB_LINKS)
	@mkdir -p $(@D)
	$(call LINK_BIN,$@,$(MPI_OBJ),$(RPATH_BUILD),$(MPI_LIBS))

$(BUILD)/molmorph/mpi_track.o: molmorph/mpi_track.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(MPI_CPPFLAGS) $(CFLAGS) -c -o $@ $<

# The plugin's installed folder, relative to the binary's (molmorph/viz_plugin.c).
$(BUILD)/molmorph/viz_plugin.o: CPPFLAGS += -DMM_VIZ_PLUGIN_REL='"$(call relpath,$(bindir),$(pkglibdir))"'

$(MANPAGE): $(MOLMORPH) $(PLUGIN) molmorph/mkman.sh
	sh molmorph/mkman.sh $(MOLMORPH) $(VERSION) >$@.tmp && mv $@.tmp $@

# molmorph.pc for the install directories of this make run (install writes
# it).  Libs.private: what a static link of libmolmorph.a needs beyond the
# packages of Requires.private (which have their own .pc files).
WRITE_PC = printf '%s\n' 'prefix=$(PREFIX)' 'libdir=$(libdir)' 'includedir=$(includedir)' '' \
  'Name: molmorph' \
  'Description: topology, voids, matching and morphing of molecular conformations' \
  'Version: $(VERSION)' 'Requires.private: jansson zlib gmp mpfr tbb' \
  'Cflags: -I$${includedir}/molmorph' 'Libs: -L$${libdir} -lmolmorph' \
  'Libs.private: -fopenmp -lstdc++ -ltbbmalloc -lm -lpthread -ldl' \
  | sed 's|=$(PREFIX)/|=$${prefix}/|' >$(1)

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
$(BUILD)/tests/test_faults $(BUILD)/tests/test_tunnels_faults: $(BUILD)/tests/%: tests/%.c tests/faults/faults.cpp $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@.o $<
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@-wrap.o tests/faults/faults.cpp
	$(CXX) $(LDFLAGS) $(FAULT_WRAP:%=-Wl,--wrap=%) -o $@ $@.o $@-wrap.o $(LIB) $(CORE_LIBS)

# The cartoon tool uses viz/cartoon.c, which is plain C (no VTK symbols).
$(BUILD)/tools/cartoon_ss: tests/tools/cartoon_ss.c $(LIB) $(VIZLIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@.o $<
	$(CXX) $(LDFLAGS) -o $@ $@.o $(VIZLIB) $(LIB) $(CORE_LIBS)

$(BUILD)/tools/%: tests/tools/%.c $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@.o $<
	$(CXX) $(LDFLAGS) -o $@ $@.o $(LIB) $(CORE_LIBS)

# The Python package (molmorph/python/): the pure-Python modules copied and
# the C extension molmorph/_core linked against libmolmorph.so by a relative
# rpath, so that PYTHONPATH=$(BUILD)/python imports it from the build tree;
# make install relinks it for $(pythondir).  Debian's /usr/bin/python3 and
# its numpy (python3-dev, python3-numpy).
PYTHON := /usr/bin/python3
PY_CONFIG := /usr/bin/python3-config
PY_SUFFIX = $(shell $(PY_CONFIG) --extension-suffix)
PY_CFLAGS = $(shell $(PY_CONFIG) --includes) \
  -I$(shell $(PYTHON) -c 'import numpy; print(numpy.get_include())')
pythondir ?= $(libdir)/python3/dist-packages
PY_DIR := $(BUILD)/python/molmorph
PY_SRC := $(wildcard molmorph/python/molmorph/*.py)
PY_OUT := $(PY_SRC:molmorph/python/molmorph/%=$(PY_DIR)/%)
PY_EXT := $(PY_DIR)/_core$(PY_SUFFIX)
PY_OBJ := $(BUILD)/python/_core.o
LINK_PY = $(CC) $(LDFLAGS) -shared -o $(1) $(PY_OBJ) $(SHLIB) $(2) -ljansson
python: $(PY_EXT) $(PY_OUT)

$(PY_OBJ): molmorph/python/_core.c $(PUBLIC_H)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(PY_CFLAGS) $(filter-out -Wstrict-prototypes,$(CFLAGS)) -fvisibility=default \
	  -Wno-missing-field-initializers -c -o $@ $<

$(PY_EXT): $(PY_OBJ) $(SHLIB_LINKS)
	@mkdir -p $(@D)
	$(call LINK_PY,$@,-Wl$(comma)-rpath$(comma)'$$ORIGIN/$(call relpath,$(PY_DIR),$(BUILD))')

$(PY_DIR)/%.py: molmorph/python/molmorph/%.py
	@mkdir -p $(@D)
	cp $< $@

deps:
	@sh tests/deps.sh $(DEB_BUILD) $(DEB_TEST)

test: deps $(MOLMORPH) $(PLUGIN) $(TEST_BIN) $(TOOL_BIN) python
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

# Relinks the binary and the plugin with the installed tree's rpath (the
# build tree's copies keep theirs), then copies everything.
install: all python
	@mkdir -p $(BUILD)/install
	$(CC) $(CPPFLAGS) $(CFLAGS) -DMM_VIZ_PLUGIN_REL='"$(call relpath,$(bindir),$(pkglibdir))"' \
	  -c -o $(BUILD)/install/viz_plugin.o molmorph/viz_plugin.c
	$(call LINK_BIN,$(BUILD)/install/molmorph,$(filter-out %/viz_plugin.o,$(CLI_OBJ)) \
	  $(BUILD)/install/viz_plugin.o,$(RPATH_BIN))
	$(call LINK_PLUGIN,$(BUILD)/install/molmorph-viz.so,$(RPATH_PLUGIN))
	$(call WRITE_PC,$(BUILD)/install/molmorph.pc)
	install -d $(DESTDIR)$(bindir) $(DESTDIR)$(libdir) $(DESTDIR)$(pkglibdir) \
	  $(DESTDIR)$(pkgconfigdir) $(DESTDIR)$(mandir)/man1 $(DESTDIR)$(includedir)/molmorph
	install -m 755 $(BUILD)/install/molmorph $(DESTDIR)$(bindir)/molmorph
	install -m 755 $(BUILD)/install/molmorph-viz.so $(DESTDIR)$(pkglibdir)/molmorph-viz.so
	install -m 755 $(SHLIB) $(DESTDIR)$(libdir)/
	ln -sf $(notdir $(SHLIB)) $(DESTDIR)$(libdir)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(libdir)/libmolmorph.so
	install -m 644 $(LIB) $(DESTDIR)$(libdir)/libmolmorph.a
	install -m 644 core/molmorph.h $(DESTDIR)$(includedir)/molmorph/molmorph.h
	for h in $(PUBLIC_H); do \
	  install -D -m 644 $$h $(DESTDIR)$(includedir)/molmorph/$$h || exit 1; done
	install -m 644 $(BUILD)/install/molmorph.pc $(DESTDIR)$(pkgconfigdir)/molmorph.pc
	install -m 644 $(MANPAGE) $(DESTDIR)$(mandir)/man1/molmorph.1
	$(call LINK_PY,$(BUILD)/install/_core$(PY_SUFFIX),-Wl$(comma)-rpath$(comma)'$$ORIGIN/$(call relpath,$(pythondir)/molmorph,$(libdir))')
	install -d $(DESTDIR)$(pythondir)/molmorph
	install -m 755 $(BUILD)/install/_core$(PY_SUFFIX) $(DESTDIR)$(pythondir)/molmorph/
	install -m 644 $(PY_SRC) $(DESTDIR)$(pythondir)/molmorph/

uninstall:
	rm -f $(DESTDIR)$(bindir)/molmorph $(DESTDIR)$(pkglibdir)/molmorph-viz.so \
	  $(DESTDIR)$(libdir)/libmolmorph.so* $(DESTDIR)$(libdir)/libmolmorph.a \
	  $(DESTDIR)$(pkgconfigdir)/molmorph.pc $(DESTDIR)$(mandir)/man1/molmorph.1
	rm -rf $(DESTDIR)$(includedir)/molmorph $(DESTDIR)$(pythondir)/molmorph
	-rmdir $(DESTDIR)$(pkglibdir) 2>/dev/null

clean:
	rm -rf build build-san bin

-include $(shell find build build-san -name '*.d' 2>/dev/null)
