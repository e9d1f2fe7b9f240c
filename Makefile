# mps: make runs the data (library → graph → plans → motions), cargo runs the code.
#
#   make demo    the pipeline on the project's own fixture clips; results in out/
#   make test    all tests
#   make check   format check, clippy with warnings as errors, tests (what CI runs)

CARGO   ?= cargo
MPS     := target/release/mps
WALKGEN := target/release/walkgen
OUT     ?= out
FIXTURE_LIB := fixtures/walks

.PHONY: all build test test-lapack check fmt clippy demo validate-gltf fixtures clean

all: build

build:
	$(CARGO) build --release --workspace

test:
	$(CARGO) test --workspace

fmt:
	$(CARGO) fmt --all

clippy:
	$(CARGO) clippy --workspace --all-targets -- -D warnings

check:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) test --workspace

# The LAPACK SVD backend (needs the system OpenBLAS: apt-get install libopenblas-dev).
test-lapack:
	$(CARGO) clippy -p mps-extract --features lapack --all-targets -- -D warnings
	OPENBLAS_NUM_THREADS=1 $(CARGO) test -p mps-extract --features lapack

$(MPS) $(WALKGEN): build

# The embedded default library: procedural walks made by walkgen (committed under
# fixtures/walks so a fresh clone needs nothing but cargo; `make fixtures` remakes them).
fixtures: build
	$(WALKGEN) demo -o $(FIXTURE_LIB)

demo: build
	@mkdir -p $(OUT)
	$(MPS) convert $(FIXTURE_LIB)/walk_normal.bvh -o $(OUT)/walk_normal.glb
	$(MPS) convert $(OUT)/walk_normal.glb -o $(OUT)/walk_normal_from_glb.bvh
	$(MPS) eval $(OUT)/walk_normal_from_glb.bvh
	$(MPS) extract $(FIXTURE_LIB) -o $(OUT)/demo.mpslib
	$(MPS) inspect $(OUT)/demo.mpslib
	@echo "demo outputs in $(OUT)/"

# Runs the Khronos glTF validator on the GLB of a real clip and a fixture clip.
validate-gltf: build
	@mkdir -p $(OUT)
	cd scripts/gltf-validate && npm ci --no-audit --no-fund --silent
	$(MPS) convert $(FIXTURE_LIB)/walk_normal.bvh -o $(OUT)/fixture.glb
	node scripts/gltf-validate/validate.mjs $(OUT)/fixture.glb

clean:
	rm -rf $(OUT)
