# Non-Cargo parts of dsm: the Fortran module, install, C/Fortran link tests.
#
#   make                      Rust library (release) + Fortran module into build/
#   make install PREFIX=DIR   DIR/lib/{libdsm.so,libdsm.a,libdsm_fortran.so,pkgconfig/dsm.pc,
#                             pkgconfig/dsm-static.pc}, DIR/include/{dsm.h,dsm.mod,dsm_ext.mod,
#                             dsm_bind.mod}; FC=flang-new-19 installs flang's modules instead
#                             (a .mod file belongs to the compiler that wrote it)
#   make test                 the C and Fortran link tests (against a staged install, shared
#                             and static, and under valgrind), then cargo test --release, then
#                             the Python package's tests (make pytest)
#   make linktest             the link tests alone
#   make setup                install missing Debian packages (scripts/setup.sh), the Python
#                             environment build/py-venv (scripts/py-setup.sh) and the dsm wheel
#   make pytest               the Python package's tests (python/tests) in build/py-venv
#   make cap                  the main job: `dsm cap` (thesis §3.3 default cap) into out/cap
#   make figures-cap          the cap figures of docs/ (Table 3.1 scan)
#   make demo                 cargo run --release --example demo
#   make bench-ffi            timing table of the C ABI at ~1k, 10k, 100k nodes
#   make lammps-venv          build/lammps-venv: the PyPI LAMMPS wheel (PLUGIN, MPI via mpich)
#   make lammps-plugin        build/lammps/dsmplugin.so (LAMMPS_PYTHON or LAMMPS_INCLUDE)
#   make lammps-test          the LAMMPS plugin tests (tests/lammps_plugin.rs) against that LAMMPS
#   make lammps-test-neb      the slow one: LAMMPS NEB of the default cap (7 MPI ranks, minutes)
CARGO ?= cargo
ifeq ($(origin FC),default)
FC := gfortran
endif
CC ?= cc
FFLAGS ?= -O2
PREFIX ?= /usr/local
BUILD := build
# Cargo's output directory (honours CARGO_TARGET_DIR).
RUSTLIB := $(or $(CARGO_TARGET_DIR),target)/release
# The C ABI crate (capi/, dsm-capi) builds libdsm_capi.{so,a}: the rlib name
# `dsm` belongs to the safe library. `make lib` copies them here under the
# installed names (no SONAME, so what links the copy needs libdsm.so).
DSMLIB := $(BUILD)/lib
VERSION := $(shell sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n 1)
# What `rustc --print native-static-libs` reports for the staticlib on Linux.
NATIVE_LIBS := -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc
STAGE := $(abspath $(BUILD)/stage)
# gcc-ar, not plain ar: binutils' ar auto-loads the LLVM 14 LTO plugin, which
# chokes on the LLVM bitcode embedded in Rust's std objects and silently drops
# their symbols from the archive index (the static link then fails).
DSM_AR ?= gcc-ar

.PHONY: all setup py-install pytest lib fortran install test check-lib-deps linktest linktest-programs demo cap figures-cap bench-ffi clean-build lammps-venv lammps-plugin lammps-test lammps-test-neb

all: lib fortran

# Cargo decides itself whether anything needs rebuilding. The workspace's default
# members (dsm and dsm-capi), with `--tests`, make Cargo resolve features as
# `cargo test` does (dev-dependencies unified); without them the two commands
# build different variants of the C ABI's libraries under the same file name and
# each rebuilds the library the other one just built.
lib:
	$(CARGO) build --release --lib --tests
	@mkdir -p $(DSMLIB)
	cp -p $(RUSTLIB)/libdsm_capi.so $(DSMLIB)/libdsm.so
	cp -p $(RUSTLIB)/libdsm_capi.a $(DSMLIB)/libdsm.a

$(DSMLIB)/libdsm.so $(DSMLIB)/libdsm.a: lib

# The Fortran modules, built per compiler (a .mod file belongs to one compiler):
# dsm_bind (private C glue), dsm (the thesis's four procedures), dsm_ext (the rest).
FC_NAME := $(notdir $(firstword $(FC)))
FBUILD := $(BUILD)/fortran/$(FC_NAME)
FMODS := dsm_bind dsm dsm_ext
FOBJS := $(FMODS:%=$(FBUILD)/%.o)
# -Wall only where the compiler knows it (flang-new ignores it with a warning).
FWARN := $(if $(findstring gfortran,$(FC_NAME)),-Wall,)

fortran: $(FOBJS) $(FBUILD)/libdsm_fortran.so $(FBUILD)/libdsm.a

$(FBUILD)/dsm_bind.o: fortran/dsm_bind.f90
	@mkdir -p $(FBUILD)
	$(FC) $(FFLAGS) -fPIC $(FWARN) -J$(FBUILD) -c $< -o $@
$(FBUILD)/dsm.o: fortran/dsm.f90 $(FBUILD)/dsm_bind.o
	$(FC) $(FFLAGS) -fPIC $(FWARN) -J$(FBUILD) -I$(FBUILD) -c $< -o $@
$(FBUILD)/dsm_ext.o: fortran/dsm_ext.f90 $(FBUILD)/dsm_bind.o
	$(FC) $(FFLAGS) -fPIC $(FWARN) -J$(FBUILD) -I$(FBUILD) -c $< -o $@

# The Fortran wrappers as a shared library that finds libdsm.so next to it.
$(FBUILD)/libdsm_fortran.so: $(FOBJS) lib
	$(FC) -shared -o $@ $(FOBJS) -L$(DSMLIB) -ldsm -Wl,-rpath,'$$ORIGIN'

# One static archive with the Rust library and the Fortran module objects.
$(FBUILD)/libdsm.a: $(FOBJS) lib
	cp $(DSMLIB)/libdsm.a $@.tmp
	$(DSM_AR) rs $@.tmp $(FOBJS)
	mv $@.tmp $@

# Absolute, so that dsm.pc and the rpath stay valid from any directory.
install: IPREFIX = $(abspath $(PREFIX))
install: all
	@test -n "$(PREFIX)"
	install -d $(IPREFIX)/lib/pkgconfig $(IPREFIX)/include
	install -m 755 $(DSMLIB)/libdsm.so $(FBUILD)/libdsm_fortran.so $(IPREFIX)/lib/
	install -m 644 $(FBUILD)/libdsm.a $(IPREFIX)/lib/
	install -m 644 include/dsm.h $(FMODS:%=$(FBUILD)/%.mod) $(IPREFIX)/include/
	sed -e 's|@PREFIX@|$(IPREFIX)|' -e 's|@VERSION@|$(VERSION)|' dsm.pc.in > $(IPREFIX)/lib/pkgconfig/dsm.pc
	sed -e 's|@PREFIX@|$(IPREFIX)|' -e 's|@VERSION@|$(VERSION)|' -e 's|@NATIVE_LIBS@|$(NATIVE_LIBS)|' \
	  dsm-static.pc.in > $(IPREFIX)/lib/pkgconfig/dsm-static.pc

# A second Fortran compiler for the link tests, when installed (make setup installs
# flang-19); FLANG= (empty) skips it.
FLANG ?= $(shell command -v flang-new-19 2>/dev/null)
LINK_DIR := $(abspath $(BUILD)/linktest)
# The compilers whose Fortran link-test results capi/tests/ffi_link.rs must find.
LINK_COMPILERS := $(FC_NAME) $(if $(FLANG),$(notdir $(FLANG)))
LINK_ENV := DSM_LINK_DIR=$(LINK_DIR) DSM_LINK_COMPILERS="$(LINK_COMPILERS)"

# The link programs first: the Fortran ones write the files that the Rust test
# capi/tests/ffi_link.rs compares with the Rust API inside the one `cargo test` run.
test: all
	$(if $(LAMMPS_INCLUDE),$(MAKE) lammps-plugin,@echo "no LAMMPS (make lammps-venv): the LAMMPS plugin tests skip")
	$(MAKE) linktest-programs
	$(MAKE) check-lib-deps
	$(LINK_ENV) $(CARGO) test --release
	$(MAKE) pytest PYTEST_ENV=DSM_PY_REQUIRE_LINK=1

# The library alone (a dependency, libdsm.so) must not pull in the CLI's crates.
check-lib-deps:
	@if $(CARGO) tree -e normal --no-default-features --prefix none | grep -E '^(clap|plotters|indicatif) '; then \
	  echo "FAIL: the library without the cli feature depends on the crates above"; exit 1; \
	else echo "library dependencies: no clap, plotters or indicatif without the cli feature"; fi

# Install into a staging prefix and build/run the C and Fortran programs
# exactly as a user would, through pkg-config; then the Fortran ones again
# against a module built by the second compiler (same libdsm.so).
linktest-programs: all
	rm -rf $(STAGE)
	$(MAKE) install PREFIX=$(STAGE)
	CC="$(CC)" FC="$(FC)" tests/c/run.sh $(STAGE) $(LINK_DIR)/c
	CC="$(CC)" FC="$(FC)" tests/fortran/run.sh $(STAGE) $(LINK_DIR)/fortran-$(FC_NAME)
ifneq ($(FLANG),)
	rm -rf $(STAGE)-flang
	$(MAKE) install FC=$(FLANG) PREFIX=$(STAGE)-flang
	FC="$(FLANG)" tests/fortran/run.sh $(STAGE)-flang $(LINK_DIR)/fortran-$(notdir $(FLANG))
else
	@echo "flang-new-19 not found: the second-compiler Fortran link tests are skipped"
endif

# The link tests alone (programs + the Rust comparison of the Fortran results).
linktest: linktest-programs
	$(LINK_ENV) $(CARGO) test --release --test ffi_link -- --nocapture

# Install the Debian packages the build and tests need, when missing.
setup:
	scripts/setup.sh
	$(MAKE) py-install

# The Python package (python/, docs/README-python.md): the pinned environment of
# python/requirements-dev.txt in build/py-venv, the abi3 wheel that maturin
# builds (into build/py-wheels), installed there. The wheel's Cargo build has a
# target directory of its own, so that it never touches what `make lib` and
# `cargo test` built (the library without the CLI features there, with them here).
PY_VENV := $(BUILD)/py-venv
PY := $(PY_VENV)/bin/python
PY_WHEELS := $(BUILD)/py-wheels
PY_TARGET := $(or $(CARGO_TARGET_DIR),target)/python-wheel

py-install:
	scripts/py-setup.sh $(PY_VENV)
	rm -rf $(PY_WHEELS)
	CARGO_TARGET_DIR=$(PY_TARGET) $(PY_VENV)/bin/maturin build --release --quiet \
	  -m python/Cargo.toml -o $(PY_WHEELS)
	$(PY) -m pip install -q --disable-pip-version-check --force-reinstall --no-deps $(PY_WHEELS)/dsm-*.whl

# The tests compare with the Rust API (examples/python_reference.rs), the CLI and,
# when `make test` has run them, the Fortran link programs' output files. An
# example needs the dev-dependencies as `--tests` does, so this builds the same
# library as `make lib` (see `lib`) and, after `cargo test`, nothing at all.
pytest: py-install
	$(CARGO) build --release --bin dsm --example python_reference
	$(LINK_ENV) $(PYTEST_ENV) $(PY) -m pytest -q python/tests

demo:
	$(CARGO) run --release --example demo

# The main job: thesis §3.3 snap-through of the default cap (α = 0.2, λ_d = 5),
# by the `dsm` binary, into $(CAP_OUT) (CSV, PNG, .vtu).
CAP_OUT ?= out/cap
DSM_BIN := $(or $(CARGO_TARGET_DIR),target)/release/dsm
cap:
	$(CARGO) build --release --bin dsm
	$(DSM_BIN) cap --out $(CAP_OUT)

# The figures of docs/ from the Table 3.1 scan (about 3 minutes).
figures-cap:
	$(CARGO) build --release --bin dsm
	$(DSM_BIN) cap --scan --no-vtk --out $(BUILD)/cap-scan
	cp $(BUILD)/cap-scan/fig3_6_force.png docs/snap_fig3_6.png
	cp $(BUILD)/cap-scan/fig3_7_regimes.png docs/snap_fig3_7.png
	cp $(BUILD)/cap-scan/fig3_8_energy_a0.2_l5.png docs/snap_fig3_8.png
	cp $(BUILD)/cap-scan/fig3_9_states_a0.2_l5.png docs/snap_fig3_9.png
	cp $(BUILD)/cap-scan/cap.csv docs/snap_scan.csv

# Timing table of the C ABI (not a test), linked like a user program.
bench-ffi: all
	rm -rf $(STAGE) && $(MAKE) install PREFIX=$(STAGE)
	@mkdir -p $(BUILD)/bench
	$(CC) -O2 tests/c/bench.c -o $(BUILD)/bench/bench_ffi \
	  $$(PKG_CONFIG_PATH=$(STAGE)/lib/pkgconfig pkg-config --cflags --libs dsm) -lm
	$(BUILD)/bench/bench_ffi

# The LAMMPS plugin (docs/README-lammps.md). LAMMPS_PYTHON: a Python whose
# `lammps` package is the PyPI wheel (it ships the style headers under
# lammps/include/lammps and mpicxx next to the interpreter); or LAMMPS_INCLUDE:
# the src/ directory (or installed include/lammps) of a LAMMPS built with the
# PLUGIN package, with MPICXX its MPI compiler. The plugin links libdsm.a
# statically, so dsmplugin.so is self-contained.
LAMMPS_WHEEL ?= lammps[mpi]==2025.7.22.4.0
LAMMPS_VENV := $(BUILD)/lammps-venv
LAMMPS_PYTHON ?= $(if $(wildcard $(LAMMPS_VENV)/bin/python),$(abspath $(LAMMPS_VENV)/bin/python))
LAMMPS_INCLUDE ?= $(if $(LAMMPS_PYTHON),$(shell $(LAMMPS_PYTHON) -c "import importlib.util as u; print(u.find_spec('lammps').submodule_search_locations[0] + '/include/lammps')"))
MPICXX ?= $(or $(wildcard $(dir $(LAMMPS_PYTHON))mpicxx),mpicxx)
LAMMPS_PLUGIN := $(BUILD)/lammps/dsmplugin.so
PLUGIN_SRC := $(wildcard plugins/lammps/*.cpp)
PLUGIN_HDR := $(wildcard plugins/lammps/*.h) include/dsm.h

lammps-venv:
	test -x $(LAMMPS_VENV)/bin/python || python3 -m venv $(LAMMPS_VENV)
	$(LAMMPS_VENV)/bin/pip install -q '$(LAMMPS_WHEEL)'

lammps-plugin: $(LAMMPS_PLUGIN)

$(LAMMPS_PLUGIN): $(PLUGIN_SRC) $(PLUGIN_HDR) lib
	@test -n "$(LAMMPS_INCLUDE)" || { echo "lammps-plugin: set LAMMPS_PYTHON or LAMMPS_INCLUDE (or run make lammps-venv)"; exit 1; }
	@mkdir -p $(dir $@)
	$(MPICXX) -std=c++17 -O2 -fPIC -shared -Wall -Wextra -DLAMMPS_SMALLBIG \
	  -I$(LAMMPS_INCLUDE) -Iplugins/lammps -Iinclude $(PLUGIN_SRC) \
	  $(DSMLIB)/libdsm.a -Wl,--exclude-libs,ALL -lpthread -ldl -lm -o $@

lammps-test: lammps-plugin
	DSM_LAMMPS_PLUGIN=$(abspath $(LAMMPS_PLUGIN)) DSM_LAMMPS_PYTHON=$(LAMMPS_PYTHON) \
	  $(CARGO) test --release --test lammps_plugin -- --nocapture

# The slow LAMMPS NEB test of the default cap (7 MPI ranks, minutes).
lammps-test-neb: lammps-plugin
	DSM_LAMMPS_PLUGIN=$(abspath $(LAMMPS_PLUGIN)) DSM_LAMMPS_PYTHON=$(LAMMPS_PYTHON) \
	  $(CARGO) test --release --test lammps_plugin neb -- --ignored --nocapture

clean-build:
	rm -rf $(BUILD)
