# Non-Cargo parts of dsm: the Fortran module, C/Fortran link tests, install.
CARGO ?= cargo

.PHONY: all test
all:
	$(CARGO) build --release

test:
	$(CARGO) test --release
