# pfr: the one entry point. `make demo`, `make test`, `make firmware`, `make bench`; drives CMake.
# SPDX-License-Identifier: MIT
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=RelWithDebInfo
.PHONY: all deps build firmware test bench demo pil-demo format clean fuzz-build fuzz-smoke fuzz coverage

all: build

deps:
	@tools/install-deps.sh

$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

firmware: deps
	cmake -S . -B $(BUILD)/arm -G Ninja -DCMAKE_TOOLCHAIN_FILE=$(CURDIR)/cmake/arm-none-eabi.cmake \
	  -DCMAKE_BUILD_TYPE=MinSizeRel
	cmake --build $(BUILD)/arm -j $(JOBS)
	@arm-none-eabi-size $(BUILD)/arm/pfr-fw.elf $(BUILD)/arm/pfr-fw-app.elf

test: build firmware
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	$(MAKE) --no-print-directory fuzz-smoke

bench: build firmware
	tools/bench.sh $(BUILD)

# The demo builds only the three programs it runs (not the tests): much less to compile.
demo: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS) --target pfr pfr-plant pfr-mcu
	$(BUILD)/bin/pfr run circle --robot articulated --mode hil --out out/demo/articulated \
	  --see-also 'the same circle on the cartesian robot=../index.html'
	$(BUILD)/bin/pfr run circle --mode hil --out out/demo \
	  --see-also 'the circle through the articulated arm (Table 7.1, HIL)=articulated/index.html'

pil-demo: deps $(BUILD)/build.ninja firmware
	cmake --build $(BUILD) -j $(JOBS) --target pfr pfr-plant pfr-pil
	$(BUILD)/bin/pfr run circle --mode pil --out out/pil-demo

format:
	@command -v clang-format >/dev/null || { echo "make format: needs clang-format (apt-get install clang-format)" >&2; exit 1; }
	@command -v git >/dev/null || { echo "make format: needs git (it formats the tracked sources)" >&2; exit 1; }
	git ls-files '*.c' '*.h' '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)

# The fuzz targets (tests/fuzz/README.md): clang + libFuzzer + ASan/UBSan in $(FUZZ_BUILD).
# fuzz-smoke (part of `make test`): every corpus input once, then FUZZ_SMOKE_SECONDS of fuzzing
# per target. `make fuzz`: FUZZ_SECONDS per target (FUZZ_TARGETS, default all), new inputs kept;
# FUZZ_RUNS also stops each target after that many executions.
FUZZ_BUILD ?= $(BUILD)/clang-fuzz
FUZZ_SMOKE_SECONDS ?= 10
FUZZ_SECONDS ?= 300
FUZZ_TARGETS ?=
FUZZ_RUNS ?=

$(FUZZ_BUILD)/build.ninja: | deps
	cmake -S . -B $(FUZZ_BUILD) -G Ninja -C tests/fuzz/config.cmake

fuzz-build: deps $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target pfr-fuzzers

fuzz-smoke: fuzz-build
	FUZZ_SMOKE_SECONDS=$(FUZZ_SMOKE_SECONDS) ctest --test-dir $(FUZZ_BUILD) --output-on-failure \
	  -j $(JOBS) -L fuzz

fuzz: fuzz-build
	FUZZ_RUNS=$(FUZZ_RUNS) tests/fuzz/fuzz.sh run $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# The sanitizer build: ASan + LeakSanitizer + UBSan (fatal), firmware included, in $(SAN_BUILD),
# with its own Cortex-M3 images (never instrumented) in $(SAN_BUILD)/arm. The whole suite runs
# there but for SAN_SKIP_LABEL, the tests that run pfr under `prlimit --as` (an ASan program
# cannot start under an address-space limit: its shadow memory is ~15 TiB;
# test_hostile_log_reader reads the same corruptions in-process instead) and the bounded
# callgrind instruction counts (label instruction-count: an instrumented tick costs several times
# an optimised one), and SAN_SKIP (a ctest
# -E regex): the articulated arm's three SIL = HIL agreement runs (70-134 k ticks each; the
# sanitized pfr-plant, ~7x slower, once paused past pfr-mcu's 200 ms watchdog at tick 74511 of
# 133632 and the run ended in a watchdog fault; make test runs them unsanitized, and the
# articulated arm runs sanitized in SIL and in PilRun). SAN_CTEST_ARGS: more ctest arguments.
SAN_BUILD ?= $(BUILD)/asan
SAN_SKIP_LABEL ?= address-space-limit|instruction-count
SAN_SKIP ?= RunHilAgreement\..*/artic_
SAN_CTEST_ARGS ?=
SAN_ENV = ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
.PHONY: sanitize

$(SAN_BUILD)/build.ninja: | deps
	cmake -S . -B $(SAN_BUILD) -G Ninja $(CMAKE_FLAGS) -DPFR_SANITIZE=ON

sanitize: deps $(SAN_BUILD)/build.ninja
	$(MAKE) --no-print-directory firmware BUILD=$(SAN_BUILD)
	cmake --build $(SAN_BUILD) -j $(JOBS)
	$(SAN_ENV) ctest --test-dir $(SAN_BUILD) --output-on-failure -j $(JOBS) \
	  $(if $(SAN_SKIP_LABEL),-LE '$(SAN_SKIP_LABEL)') $(if $(SAN_SKIP),-E '$(SAN_SKIP)') \
	  $(SAN_CTEST_ARGS)

# Debugging the board image: `make qemu` runs $(IMAGE) (pfr-fw: the boot self-check; pfr-fw-echo,
# pfr-fw-app: see firmware/port/lm3s6965) on QEMU's lm3s6965evb, halted before its first
# instruction (-S) until a debugger attaches on localhost:$(GDB_PORT); UART0 is this terminal,
# Ctrl-A X quits. `make gdb` from a second terminal is that debugger, with the same image's symbols.
# The stub listens on localhost only (QEMU's -s would listen on every interface, and with
# semihosting a debugger can make the guest write files on this machine). Semihosting stays with
# QEMU (target=native), as in tests/board, instead of moving to gdb once it attaches, so the
# self-check's exit ends QEMU the same way with or without a debugger.
IMAGE ?= pfr-fw
GDB_PORT ?= 1234
.PHONY: qemu gdb

qemu: firmware
	qemu-system-arm -M lm3s6965evb -nographic -semihosting-config enable=on,target=native \
	  -kernel $(BUILD)/arm/$(IMAGE).elf -gdb tcp:localhost:$(GDB_PORT) -S

gdb: firmware
	gdb-multiarch $(BUILD)/arm/$(IMAGE).elf -ex 'target remote localhost:$(GDB_PORT)'

# Branch coverage of the firmware (issue 16): gcc --coverage at -O0 on the firmware C
# (-DPFR_COVERAGE=ON, cmake/pfr.cmake) in $(COV_BUILD), the whole suite but for COV_SKIP (the
# board and PIL tests, board.*, Pil* and LinkBoard.*: they run the Cortex-M3 images under QEMU,
# which write no gcov data; bench.smoke, which runs the PIL benchmark; and
# bench.instruction_counts, whose bounds are an optimised build's), then gcovr over
# firmware/core and firmware/app:
# the per-file branch table and the totals (lines, functions, branches) on stdout and in
# $(COV_BUILD)/coverage.txt, $(COV_BUILD)/coverage.json (gcovr --json-summary; tools/bench.sh
# reports its branch_percent as fw_branch_coverage) and the annotated sources in
# $(COV_BUILD)/coverage-html/index.html. Branches marked GCOVR_EXCL_BR_* in the firmware are
# the unreachable ones, each with its reason. COV_CTEST_ARGS: more ctest arguments (e.g.
# -R '^Fw', the firmware tests alone, which tools/bench.sh runs).
COV_BUILD ?= $(BUILD)/coverage
COV_SKIP ?= ^(board\.|Pil|LinkBoard\.|bench\.smoke$$|bench\.instruction_counts$$)
COV_CTEST_ARGS ?=
COV_GCOVR = gcovr --root $(CURDIR) --filter '$(CURDIR)/firmware/(core|app)/' \
  --exclude-unreachable-branches --exclude-throw-branches $(COV_BUILD)
.PHONY: coverage

$(COV_BUILD)/build.ninja: | deps
	cmake -S . -B $(COV_BUILD) -G Ninja $(CMAKE_FLAGS) -DPFR_COVERAGE=ON

coverage: deps $(COV_BUILD)/build.ninja
	cmake --build $(COV_BUILD) -j $(JOBS)
	find $(COV_BUILD) -name '*.gcda' -delete
	mkdir -p $(COV_BUILD)/coverage-html
	@# A failed test fails the target, after the report of what ran (timing tests can fail on a
	@# loaded machine; the figures are then a lower bound).
	rc=0; ctest --test-dir $(COV_BUILD) --output-on-failure -j $(JOBS) -E '$(COV_SKIP)' \
	  $(COV_CTEST_ARGS) || rc=$$?; \
	$(COV_GCOVR) --branches --txt $(COV_BUILD)/coverage-table.txt --print-summary \
	  --json-summary $(COV_BUILD)/coverage.json --json-summary-pretty \
	  --html-details $(COV_BUILD)/coverage-html/index.html >$(COV_BUILD)/coverage-summary.txt && \
	cat $(COV_BUILD)/coverage-table.txt $(COV_BUILD)/coverage-summary.txt >$(COV_BUILD)/coverage.txt && \
	cat $(COV_BUILD)/coverage.txt || exit 1; \
	[ $$rc -eq 0 ] || { echo "make coverage: tests failed (above): the figures count those that ran" >&2; exit $$rc; }
