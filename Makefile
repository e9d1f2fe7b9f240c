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

.PHONY: all build test test-lapack check fmt clippy demo demo-real validate-gltf fixtures clean bench bench-data results
# Keep the intermediate artifacts (plans) so a second `make` redoes nothing.
.SECONDARY:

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

# A real single-node Slurm cluster (munged, slurmctld, slurmd in a temporary folder; Debian's
# slurm-wlm and munge installed when missing) runs a routes file as a 4-task array job, one
# `--shard` a task, and checks every plan against the one-process batch (docs/CLUSTER.md).
# It uses the dev-profile mps that `make check` has already built (about 20 s in all).
.PHONY: test-slurm
test-slurm:
	$(CARGO) build -p mps-cli
	MPS=$(CURDIR)/$(or $(CARGO_TARGET_DIR),target)/debug/mps scripts/test-slurm.sh

$(MPS) $(WALKGEN): build

# The embedded default library: procedural walks made by walkgen (committed under
# fixtures/walks so a fresh clone needs nothing but cargo; `make fixtures` remakes them).
fixtures: build
	$(WALKGEN) demo -o $(FIXTURE_LIB)

# The pipeline as file targets: library → graph → plans → motions. `make` redoes only
# what changed; `make -j` plans routes in parallel on one graph.
ROUTE_circle := circle:radius=3
ROUTE_sine   := sine:amplitude=1,wavelength=8,length=40
ROUTES       := circle sine

$(OUT)/demo.mpslib: $(wildcard $(FIXTURE_LIB)/*.bvh) | $(MPS)
	@mkdir -p $(OUT)
	$(MPS) extract $(FIXTURE_LIB) -o $@

$(OUT)/demo.mpsgraph: $(OUT)/demo.mpslib
	$(MPS) graph $< -o $@

$(OUT)/demo-%.mpsplan: $(OUT)/demo.mpsgraph
	$(MPS) plan $< --route $(ROUTE_$*) -o $@

$(OUT)/demo-%.bvh: $(OUT)/demo-%.mpsplan $(OUT)/demo.mpsgraph
	$(MPS) assemble $< --graph $(OUT)/demo.mpsgraph -o $@ -o $(OUT)/demo-$*.glb -o $(OUT)/demo-$*.svg -o $(OUT)/demo-$*.html
	$(MPS) eval $@ --route $(ROUTE_$*)

demo: build $(foreach r,$(ROUTES),$(OUT)/demo-$(r).bvh)
	@echo "demo outputs in $(OUT)/: $(foreach r,$(ROUTES),demo-$(r).bvh demo-$(r).glb demo-$(r).svg demo-$(r).html)"

# The same on the paper-analogue clips (Bandai Namco "walk normal" and "walk feminine").
MOCAP ?= ../shared/mocap
PAPER_CLIPS := $(MOCAP)/bandai_namco_1/dataset-1_walk_normal_001.bvh $(MOCAP)/bandai_namco_1/dataset-1_walk_feminine_001.bvh

$(OUT)/paper.mpslib: $(PAPER_CLIPS) | $(MPS)
	@mkdir -p $(OUT)
	$(MPS) extract $(PAPER_CLIPS) -o $@

$(OUT)/paper.mpsgraph: $(OUT)/paper.mpslib
	$(MPS) graph $< -o $@

$(OUT)/paper-%.mpsplan: $(OUT)/paper.mpsgraph
	$(MPS) plan $< --route $(ROUTE_$*) -o $@

$(OUT)/paper-%.bvh: $(OUT)/paper-%.mpsplan $(OUT)/paper.mpsgraph
	$(MPS) assemble $< --graph $(OUT)/paper.mpsgraph -o $@ -o $(OUT)/paper-$*.glb -o $(OUT)/paper-$*.svg -o $(OUT)/paper-$*.html
	$(MPS) eval $@ --route $(ROUTE_$*)

demo-real: build $(foreach r,$(ROUTES),$(OUT)/paper-$(r).bvh)
	@echo "outputs in $(OUT)/: $(foreach r,$(ROUTES),paper-$(r).bvh paper-$(r).glb paper-$(r).svg paper-$(r).html)"

# docs/RESULTS.md and its pictures (docs/results/) regenerated from scratch by
# scripts/results.py (python3 standard library; rsvg-convert for the PNGs, skipped without
# it); intermediates in $(OUT)/results/. Without $(MOCAP) only the fixture sections.
results: build
	python3 scripts/results.py --mps $(MPS) --mocap $(MOCAP) --out $(OUT)/results --docs docs

# Runs the Khronos glTF validator on the GLB of a real clip and a fixture clip.
validate-gltf: build
	@mkdir -p $(OUT)
	cd scripts/gltf-validate && npm ci --no-audit --no-fund --silent
	$(MPS) convert $(FIXTURE_LIB)/walk_normal.bvh -o $(OUT)/fixture.glb
	node scripts/gltf-validate/validate.mjs $(OUT)/fixture.glb

# Benchmarks (SPEC §6, docs/BENCHMARKS.md): criterion for the kernels, then mps-bench runs
# the release mps on the real clips and on synthetic libraries of BENCH_SIZES primitives
# (made once by bench-data with walkgen, cached under bench/cache, which git ignores) and
# prints one report, kept under bench/. `make bench BENCH_SIZES="1000 10000 100000"` adds
# the 100k library (about 10 min more); BENCH_PLAN_TIMEOUT caps each plan run (seconds);
# BENCH_README=README.md also puts the report into the README's Benchmarks section.
BENCH_SIZES        ?= 1000 10000
BENCH_RUNS         ?= 3
BENCH_PLAN_TIMEOUT ?= 20
BENCH_README       ?=
BENCH_DATA         := bench/cache
BENCH_TARGET       := $(or $(CARGO_TARGET_DIR),target)

$(BENCH_DATA)/synthetic-%/lib.mpslib: | build
	scripts/make-synthetic-library.sh $* 1 $(BENCH_DATA)/synthetic-$*

bench-data: $(foreach n,$(BENCH_SIZES),$(BENCH_DATA)/synthetic-$(n)/lib.mpslib)

bench: build bench-data bench-tiled
	$(CARGO) bench -p mps-bench --bench kernels
	$(BENCH_TARGET)/release/mps-bench --data $(BENCH_DATA) --sizes "$(BENCH_SIZES)" --tiled "$(TILED_COPIES)" --runs $(BENCH_RUNS) \
		--plan-timeout $(BENCH_PLAN_TIMEOUT) --criterion $(BENCH_TARGET)/criterion $(if $(BENCH_README),--readme $(BENCH_README))

# Tiled real-clip libraries (scripts/make-tiled-library.sh): TILED_COPIES varied copies of
# the 35 Bandai Namco clips; 20 copies ≈ 12k primitives, 165 ≈ 100k (several minutes; its
# graph is where a short plan and its assembly are measured beside the paper graph).
TILED_COPIES       ?= 2 20 165
.PHONY: bench-tiled
$(BENCH_DATA)/tiled-%/lib.mpslib: | build
	scripts/make-tiled-library.sh $* 1 $(BENCH_DATA)/tiled-$*

bench-tiled: $(foreach n,$(TILED_COPIES),$(BENCH_DATA)/tiled-$(n)/lib.mpslib)

clean:
	rm -rf $(OUT)
