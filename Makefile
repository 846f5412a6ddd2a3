# Non-Cargo parts of dsm: the Fortran module, install, C/Fortran link tests.
#
#   make                      Rust library (release) + Fortran module into build/
#   make install PREFIX=DIR   DIR/lib/{libdsm.so,libdsm.a,libdsm_fortran.so,pkgconfig/dsm.pc,
#                             pkgconfig/dsm-static.pc}, DIR/include/{dsm.h,dsm.mod}
#   make test                 cargo test --release, then the C and Fortran link tests
#                             (against a staged install, shared and static, and under valgrind)
#   make demo                 cargo run --release --example demo
CARGO ?= cargo
ifeq ($(origin FC),default)
FC := gfortran
endif
CC ?= cc
FFLAGS ?= -O2
PREFIX ?= /usr/local
BUILD := build
RUSTLIB := target/release
VERSION := $(shell sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n 1)
# What `rustc --print native-static-libs` reports for the staticlib on Linux.
NATIVE_LIBS := -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc
STAGE := $(abspath $(BUILD)/stage)
# gcc-ar, not plain ar: binutils' ar auto-loads the LLVM 14 LTO plugin, which
# chokes on the LLVM bitcode embedded in Rust's std objects and silently drops
# their symbols from the archive index (the static link then fails).
DSM_AR ?= gcc-ar

.PHONY: all lib fortran install test linktest demo clean-build FORCE

all: lib fortran

# Cargo decides itself whether anything needs rebuilding.
lib:
	$(CARGO) build --release --lib

$(RUSTLIB)/libdsm.so $(RUSTLIB)/libdsm.a: lib

fortran: $(BUILD)/dsm.mod $(BUILD)/libdsm_fortran.so $(BUILD)/libdsm.a

$(BUILD)/dsm.o $(BUILD)/dsm.mod: fortran/dsm.f90
	@mkdir -p $(BUILD)
	$(FC) $(FFLAGS) -fPIC -Wall -J$(BUILD) -c fortran/dsm.f90 -o $(BUILD)/dsm.o

# The Fortran wrappers as a shared library that finds libdsm.so next to it.
$(BUILD)/libdsm_fortran.so: $(BUILD)/dsm.o lib
	$(FC) -shared -o $@ $(BUILD)/dsm.o -L$(RUSTLIB) -ldsm -Wl,-rpath,'$$ORIGIN'

# One static archive with the Rust library and the Fortran module object.
$(BUILD)/libdsm.a: $(BUILD)/dsm.o lib
	cp $(RUSTLIB)/libdsm.a $@.tmp
	$(DSM_AR) rs $@.tmp $(BUILD)/dsm.o
	mv $@.tmp $@

install: all
	install -d $(PREFIX)/lib/pkgconfig $(PREFIX)/include
	install -m 755 $(RUSTLIB)/libdsm.so $(BUILD)/libdsm_fortran.so $(PREFIX)/lib/
	install -m 644 $(BUILD)/libdsm.a $(PREFIX)/lib/
	install -m 644 include/dsm.h $(BUILD)/dsm.mod $(PREFIX)/include/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' dsm.pc.in > $(PREFIX)/lib/pkgconfig/dsm.pc
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' -e 's|@NATIVE_LIBS@|$(NATIVE_LIBS)|' \
	  dsm-static.pc.in > $(PREFIX)/lib/pkgconfig/dsm-static.pc

test: all
	$(CARGO) test --release
	$(MAKE) linktest

# Install into a staging prefix and build/run the C and Fortran programs
# exactly as a user would, through pkg-config.
linktest: all
	rm -rf $(STAGE)
	$(MAKE) install PREFIX=$(STAGE)
	CC="$(CC)" FC="$(FC)" tests/c/run.sh $(STAGE) $(abspath $(BUILD)/linktest/c)
	CC="$(CC)" FC="$(FC)" CARGO="$(CARGO)" tests/fortran/run.sh $(STAGE) $(abspath $(BUILD)/linktest/fortran)

demo:
	$(CARGO) run --release --example demo

clean-build:
	rm -rf $(BUILD)
