# stance — build, test, benchmark.  C99, libc + libm (+ pthreads), one static binary.
CC      ?= gcc
CFLAGS  ?= -O3 -fno-math-errno
WARN     = -std=c99 -Wall -Wextra -pedantic -Werror -D_POSIX_C_SOURCE=200809L
INC      = -Iinclude -Isrc
LDLIBS   = -lm -lpthread
SAN      = -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all

# the layers of src/, bottom up (src/README.md): a file includes only its own layer's
# headers and those of layers before it (tests/cli_layers.sh checks it)
LAYERS   = base math io integrate model dynamics muscle contact control sim analysis \
           search evaluate view import cli
# the engine: every layer but cli, the library build/libstance.a; the command's own
# objects (src/cli/*.c but its entry point) join them in bin/stance and the tests
ENGINE_SRC = $(foreach l,$(filter-out cli,$(LAYERS)),$(wildcard src/$(l)/*.c))
ENGINE_OBJ = $(ENGINE_SRC:src/%.c=build/rel/%.o)
CLI_SRC  = $(filter-out src/cli/main.c,$(wildcard src/cli/*.c))
LIB_SRC  = $(ENGINE_SRC) $(CLI_SRC)
LIB_OBJ  = $(LIB_SRC:src/%.c=build/rel/%.o)
SAN_OBJ  = $(LIB_SRC:src/%.c=build/san/%.o)
# the examples (examples/*.c), built against the library and the public headers only
EXAMPLES = $(basename $(notdir $(wildcard examples/*.c)))

# make install: PREFIX/bin/stance, PREFIX/lib/libstance.a, PREFIX/include/stance/,
# PREFIX/share/stance/ (the data: params/), PREFIX/lib/pkgconfig/stance.pc; DESTDIR
# stages it (the installed copy still looks for its data in PREFIX/share/stance)
PREFIX  ?= /usr/local
DESTDIR ?=
IPREFIX  = $(abspath $(PREFIX))
DATADIR  = $(IPREFIX)/share/stance
VERSION  = $(shell sed -n 's/^\#define STANCE_VERSION *"\(.*\)"$$/\1/p' include/stance/base/version.h)
HEADERS  = $(wildcard include/stance/*.h include/stance/*/*.h)
TESTS    = $(basename $(notdir $(wildcard tests/test_*.c)))
BENCHES  = $(basename $(notdir $(wildcard tests/bench_*.c)))
HDR      = $(wildcard include/stance/*.h include/stance/*/*.h src/*/*.h) $(wildcard tests/*.h)

REF     ?= ../shared/ref/opensim-models/gait2392_millard2012muscle.osim

# the compiler and flags of the last build: what they compile is rebuilt when they change
FLAGS    = build/flags.txt
$(shell mkdir -p build && (echo '$(CC) $(CFLAGS)' | cmp -s - $(FLAGS) || echo '$(CC) $(CFLAGS)' > $(FLAGS)))

.PHONY: all check test bench models clean fuzz check-valgrind check-cluster lib examples \
        install uninstall
# keep the sanitizer objects between runs
.SECONDARY:
all: bin/stance build/libstance.a

lib: build/libstance.a

build/libstance.a: $(ENGINE_OBJ)
	@rm -f $@
	ar rcs $@ $^

examples: $(EXAMPLES:%=build/examples/%)

build/examples/%: examples/%.c build/libstance.a $(HEADERS) $(FLAGS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -std=c99 -Wall -Wextra -pedantic -Werror -Iinclude -o $@ $< build/libstance.a $(LDLIBS)

bin/stance: build/rel/cli/main.o $(LIB_OBJ)
	@mkdir -p bin
	$(CC) $(CFLAGS) -static -o $@ $^ $(LDLIBS)

build/rel/%.o: src/%.c $(HDR) $(FLAGS)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(WARN) $(INC) -c -o $@ $<

build/san/%.o: src/%.c $(HDR)
	@mkdir -p $(@D)
	$(CC) -O1 -g $(SAN) $(WARN) $(INC) -c -o $@ $<

build/rel/test_%: tests/test_%.c $(LIB_OBJ) $(HDR) $(FLAGS)
	$(CC) $(CFLAGS) $(WARN) $(INC) -o $@ $< $(LIB_OBJ) $(LDLIBS)

build/san/test_%: tests/test_%.c $(SAN_OBJ) $(HDR)
	$(CC) -O1 -g $(SAN) $(WARN) $(INC) -o $@ $< $(SAN_OBJ) $(LDLIBS)

build/rel/bench_%: tests/bench_%.c $(LIB_OBJ) $(HDR) $(FLAGS)
	$(CC) $(CFLAGS) $(WARN) $(INC) -o $@ $< $(LIB_OBJ) $(LDLIBS)

# make check: unit tests as shipped, again under ASan/UBSan, then the CLI tests (the
# examples among them)
check: bin/stance build/libstance.a examples $(TESTS:%=build/rel/%) $(TESTS:%=build/san/%)
	@sh tests/run_all.sh $(TESTS)

test: check

bench: bin/stance $(BENCHES:%=build/rel/%)
	@for b in $(BENCHES); do ./build/rel/$$b || exit 1; done

# regenerate the committed 70-muscle model from the OpenSim reference file
models: bin/stance
	sh scripts/make_models.sh $(REF)

# fuzz every parser with libFuzzer + ASan/UBSan (needs clang), FUZZ_SECONDS each
# (default 60); prints the executions reached. See tests/fuzz/run.sh.
fuzz:
	@FUZZ_SECONDS=$(or $(FUZZ_SECONDS),60) sh tests/fuzz/run.sh

# one short simulation and one fk under valgrind (leaks and invalid accesses are errors),
# on a dynamically linked copy of bin/stance (same objects: valgrind cannot follow
# malloc inside a static binary)
check-valgrind: build/rel/stance-dyn
	valgrind -q --error-exitcode=1 --leak-check=full ./build/rel/stance-dyn simulate --duration 0.05 >/dev/null
	valgrind -q --error-exitcode=1 --leak-check=full ./build/rel/stance-dyn fk params/model/gait2392_70 params/motion/stand_and_squat.mot >/dev/null
	@echo "check-valgrind: no errors"

# a small study through a real single-node Slurm cluster (started and stopped by the
# test) and GNU parallel, each with a job killed and resumed, against a serial run of
# the same lines, byte for byte (tests/cluster_study.sh). Needs root, slurm-wlm, munge
# and parallel; says SKIP and why for what it cannot run. About 3 min on 2 cores.
check-cluster: bin/stance
	@sh tests/cluster_study.sh

build/rel/stance-dyn: build/rel/cli/main.o $(LIB_OBJ)
	$(CC) $(CFLAGS) -o $@ $^ $(LDLIBS)

# the installed library and binary look for the data in DATADIR too (base/data.h)
install: build/rel/cli/main.o $(LIB_OBJ)
	@mkdir -p build/install
	$(CC) $(CFLAGS) $(WARN) $(INC) -DSTANCE_DATADIR='"$(DATADIR)"' -c -o build/install/data.o src/base/data.c
	@rm -f build/install/libstance.a
	ar rcs build/install/libstance.a $(filter-out build/rel/base/data.o,$(ENGINE_OBJ)) build/install/data.o
	$(CC) $(CFLAGS) -static -o build/install/stance build/rel/cli/main.o $(CLI_SRC:src/%.c=build/rel/%.o) build/install/libstance.a $(LDLIBS)
	mkdir -p $(DESTDIR)$(IPREFIX)/bin $(DESTDIR)$(IPREFIX)/lib/pkgconfig $(DESTDIR)$(DATADIR)
	cp build/install/stance $(DESTDIR)$(IPREFIX)/bin/stance
	cp build/install/libstance.a $(DESTDIR)$(IPREFIX)/lib/libstance.a
	for h in $(HEADERS); do d=$(DESTDIR)$(IPREFIX)/$$(dirname $$h); mkdir -p $$d && cp $$h $$d/ || exit 1; done
	cp -R params/. $(DESTDIR)$(DATADIR)/
	printf 'prefix=%s\nincludedir=$${prefix}/include\nlibdir=$${prefix}/lib\ndatadir=$${prefix}/share/stance\n\nName: stance\nDescription: musculoskeletal stance on a moving floor (Kaminishi et al. 2019): the engine\nVersion: %s\nCflags: -I$${includedir}\nLibs: -L$${libdir} -lstance -lm -lpthread\n' \
	    '$(IPREFIX)' '$(VERSION)' > $(DESTDIR)$(IPREFIX)/lib/pkgconfig/stance.pc

# what install put there, and the folders it leaves empty
uninstall:
	rm -f $(DESTDIR)$(IPREFIX)/bin/stance $(DESTDIR)$(IPREFIX)/lib/libstance.a \
	    $(DESTDIR)$(IPREFIX)/lib/pkgconfig/stance.pc $(HEADERS:%=$(DESTDIR)$(IPREFIX)/%)
	rm -rf $(DESTDIR)$(DATADIR)
	for d in include/stance/*/ include/stance include share lib/pkgconfig lib bin; do \
	    rmdir $(DESTDIR)$(IPREFIX)/$$d 2>/dev/null; done; true

clean:
	rm -rf build bin
