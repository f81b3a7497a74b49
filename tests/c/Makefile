# Builds the SeatSuspension FMU's shared library from every .c file in the
# FMU's own sources/ folder, twice, and the C driver (fmi_driver*.c) against
# each:
#   asan      -fsanitize=address,undefined, -O1 -g   -> $(OUT)/asan/
#   valgrind  plain -O1 -g, run under valgrind       -> $(OUT)/valgrind/
#
#   make -C tests/c                     # build and run both (FMU from build/)
#   make -C tests/c run-asan            # only the sanitizer run
#   make -C tests/c run-valgrind        # only the valgrind run (--quick loops)
#   make -C tests/c repro               # reproductions of known FMU bugs
#   make -C tests/c OUT=/tmp/x FMU=path/to/SeatSuspension.fmu
#   make -C tests/c SRC=path/to/unzipped/sources   # skip the unzip (the model
#                                       # description is then SRC/../modelDescription.xml)
#
# The driver knows the FMU's interface only from its modelDescription.xml and
# the FMI state table ../fmi2_states.json: gen_header.py writes both into
# $(OUT)/gen/fmi_driver_generated.h.
#
# Build the FMU first (python build_fmu.py). Needs gcc, make, python3 and,
# for run-valgrind, valgrind.

FMU      ?= ../../build/SeatSuspension.fmu
OUT      ?= build
PYTHON   ?= python3
# gcc unless CC is given (make's built-in default is cc)
ifeq ($(origin CC),default)
CC := gcc
endif
SRC      ?= $(OUT)/fmu/sources
MD       ?= $(SRC)/../modelDescription.xml
STATES   := $(abspath ../fmi2_states.json)
GEN      := $(OUT)/gen/fmi_driver_generated.h
# Extra driver arguments, e.g. DRIVER_ARGS="states fmustate".
DRIVER_ARGS ?=
# --quick shortens the long loops (valgrind is ~20x slower); every check stays.
VALGRIND_ARGS ?= --quick

# Unzip the FMU only when no SRC is given.
ifeq ($(origin SRC),file)
UNZIPPED := $(OUT)/fmu/.unzipped
endif
# Whatever the FMU ships: its source list lives in the model description's
# <SourceFiles>, and every .c file of sources/ is compiled (the shell expands
# the pattern when the recipe runs, after the unzip).
FMU_DEPS    := $(UNZIPPED) $(wildcard $(SRC)/*.c $(SRC)/*.h)
DRIVER_SRCS := $(abspath $(wildcard fmi_driver*.c))
DRIVER_DEPS := $(DRIVER_SRCS) $(abspath fmi_driver.h) $(GEN)

# The same warnings and visibility as build_fmu.py, so that what passes
# here is what ships.
WARN      := -std=c99 -Wall -Wextra -Werror -pedantic
LIBFLAGS  := $(WARN) -fPIC -fvisibility=hidden -shared -Wl,-z,defs
DRVFLAGS  := $(WARN) -D_POSIX_C_SOURCE=200809L -pthread -I$(SRC) -I$(OUT)/gen
SANITIZE  := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1
DEBUG     := -g -O1

# Any sanitizer report ends the run with a nonzero exit code.
ASAN_ENV := ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1 \
            UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=87
VALGRIND := valgrind --error-exitcode=1 --leak-check=full --show-leak-kinds=definite,indirect \
            --errors-for-leak-kinds=definite,indirect --track-fds=no --quiet

.PHONY: all asan valgrind run-asan run-valgrind repro clean
all: run-asan run-valgrind

asan: $(OUT)/asan/SeatSuspension.so $(OUT)/asan/fmi_driver
valgrind: $(OUT)/valgrind/SeatSuspension.so $(OUT)/valgrind/fmi_driver

$(OUT)/fmu/.unzipped: $(FMU)
	rm -rf $(OUT)/fmu
	@mkdir -p $(OUT)/fmu
	$(PYTHON) -m zipfile -e $(FMU) $(OUT)/fmu
	@touch $@

$(GEN): gen_header.py $(STATES) $(UNZIPPED) $(wildcard $(MD))
	$(PYTHON) gen_header.py $(MD) $(STATES) $@

$(OUT)/asan/SeatSuspension.so: $(FMU_DEPS)
	@mkdir -p $(@D)
	$(CC) $(LIBFLAGS) $(SANITIZE) -I$(SRC) $(SRC)/*.c -o $@ -lm

$(OUT)/asan/fmi_driver: $(DRIVER_DEPS) $(FMU_DEPS)
	@mkdir -p $(@D)
	$(CC) $(DRVFLAGS) $(SANITIZE) $(DRIVER_SRCS) -o $@ -ldl -lm

$(OUT)/valgrind/SeatSuspension.so: $(FMU_DEPS)
	@mkdir -p $(@D)
	$(CC) $(LIBFLAGS) $(DEBUG) -I$(SRC) $(SRC)/*.c -o $@ -lm

$(OUT)/valgrind/fmi_driver: $(DRIVER_DEPS) $(FMU_DEPS)
	@mkdir -p $(@D)
	$(CC) $(DRVFLAGS) $(DEBUG) $(DRIVER_SRCS) -o $@ -ldl -lm

# Reproductions of known FMU bugs (repro_bugs.c): exit 1 = still there.
$(OUT)/asan/repro_bugs: $(abspath repro_bugs.c fmi_driver_common.c fmi_driver.h) $(GEN) $(FMU_DEPS)
	@mkdir -p $(@D)
	$(CC) $(DRVFLAGS) $(SANITIZE) $(abspath repro_bugs.c fmi_driver_common.c) -o $@ -ldl -lm

REPROS := input-derivative-order deserialize-tolerances tight-tolerance-message
repro: $(OUT)/asan/SeatSuspension.so $(OUT)/asan/repro_bugs
	@for r in $(REPROS); do echo "== $$r"; $(ASAN_ENV) $(OUT)/asan/repro_bugs $(abspath $(OUT)/asan/SeatSuspension.so) $$r; echo "exit $$?"; done

run-asan: asan
	$(ASAN_ENV) $(OUT)/asan/fmi_driver $(abspath $(OUT)/asan/SeatSuspension.so) $(DRIVER_ARGS)

run-valgrind: valgrind
	$(VALGRIND) $(OUT)/valgrind/fmi_driver $(abspath $(OUT)/valgrind/SeatSuspension.so) $(VALGRIND_ARGS) $(DRIVER_ARGS)

clean:
	rm -rf $(OUT)
