# SPDX-License-Identifier: Apache-2.0
# Thin wrapper: every target installs what is missing, configures with Ninja (Release) and builds.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build demo test sanitize-build sanitize tsan fuzz bench scale install package clean beyond-four-points seed-square-data
deps:
	@./scripts/install-deps.sh
configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null
build: configure
	@cmake --build $(BUILD) -j $(JOBS)
demo: build
	@mkdir -p $(BUILD)/demo
	@$(BUILD)/p4pcal budget
	@echo
	@echo "p4pcal calibrate on the real chessboard set (data/opencv-chessboard-9x6-left):"
	@# Exit 5: calibrated, every file written, not usable yet (the set's residual pattern; docs/verdict.md).
	@$(BUILD)/p4pcal calibrate --target checkerboard:9x6:25 --images data/opencv-chessboard-9x6-left \
	  --output $(BUILD)/demo/left-camera.yaml --csv $(BUILD)/demo/left-views.csv --report $(BUILD)/demo/report \
	  --threads $(JOBS) || [ $$? -eq 5 ]
	@echo
	@echo "p4pcal pose on the same set with that camera (intrinsics covariance included in the sigmas):"
	@$(BUILD)/p4pcal pose --camera $(BUILD)/demo/left-camera.yaml \
	  --target checkerboard:9x6:25 --images data/opencv-chessboard-9x6-left --threads $(JOBS)
	@echo
	@echo "p4pcal pose on the seed's 4-marker square rendered at the Table 4 attitudes (data/seed-square-table4):"
	@$(BUILD)/p4pcal pose --camera data/seed-square-table4/camera.yaml --target square:450:40 \
	  --images data/seed-square-table4 --pixel-sigma 0.3 --threads $(JOBS)
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
# The suite under AddressSanitizer and UndefinedBehaviorSanitizer, and the libFuzzer targets, in one
# clang build (build-asan/): the library is compiled once with -fsanitize=fuzzer-no-link,address,undefined
# for both (each full build of the library is about a quarter of CI; clang compiles it about a third
# faster than GCC under the sanitizers: 72 s against 110 s for estimators/closed_form.cc).
# SANITIZE_SKIP: the tests that repeat one code path hundreds of times to measure a statistic
# (Monte Carlo spreads, false-alarm rates, misidentification counts over many renders). Under the
# sanitizers they add no path the single-shot tests do not run, and were 40 % of the Release
# suite's time (560 of 902 s); `make test` runs them all.
SANITIZE_BUILD = build-asan
SANITIZE_CMAKE = -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS=-O1 \
  -DP4PCAL_SANITIZE=ON -DP4PCAL_FUZZ=ON -DP4PCAL_BUILD_BENCH=OFF -DP4PCAL_PYTHON=OFF
# (One alternative per line: make joins continued lines with a space, which a regex would keep.)
SANITIZE_SKIP := UncertaintyMatchesMonteCarlo|NoMisidentifiedPoint|CornerAccuracyAgainstChessboard
SANITIZE_SKIP := $(SANITIZE_SKIP)|ReportedCovarianceIsHonest|CircleGridCentresWithBiasCorrection
SANITIZE_SKIP := $(SANITIZE_SKIP)|OnClutteredRenders|FalseAlarmRate|RenderedDoubleSphereImages
SANITIZE_SKIP := $(SANITIZE_SKIP)|GuidedNeedsFewerViewsThanRandomOrders|GuidedSelectionBeatsRandomSelection
SANITIZE_SKIP := $(SANITIZE_SKIP)|AutoKeeps
SANITIZE_SKIP := $(SANITIZE_SKIP)|TwoCameraCovarianceMatchesMonteCarlo|ThreeCamerasWithoutACommonFrameMatchMonteCarlo
SANITIZE_SKIP := $(SANITIZE_SKIP)|IntrinsicsPriorIsHonest|BothPartsOfThePointsSigmaMatchMonteCarlo
SANITIZE_SKIP := $(SANITIZE_SKIP)|IndependentCalibrationsOfOneRigAgree|FourFisheyeCamerasAroundASquareMatchMonteCarlo
SANITIZE_SKIP := $(SANITIZE_SKIP)|ASplinedCameraTriangulatesHonestly
sanitize-build: deps
	@cmake -S . -B $(SANITIZE_BUILD) -G Ninja $(SANITIZE_CMAKE) >/dev/null
	@cmake --build $(SANITIZE_BUILD) -j $(JOBS)
sanitize: sanitize-build
	@cd $(SANITIZE_BUILD) && ctest --output-on-failure -j $(JOBS) -E '$(SANITIZE_SKIP)'
# The threaded paths (Monte Carlo, batch pose, batch detection for calibrate) under ThreadSanitizer:
# a third build (clang) of just those tests, whose threaded cases run with halt_on_error. OpenCV and
# TBB are not built with TSan: tests/tsan.supp says what is suppressed there and why.
TSAN_TESTS = simulate_test image_pose_test detect_real_test
tsan: deps
	@cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS=-O1 \
	  -DP4PCAL_TSAN=ON -DP4PCAL_BUILD_BENCH=OFF -DP4PCAL_PYTHON=OFF >/dev/null
	@cmake --build build-tsan -j $(JOBS) --target $(TSAN_TESTS)
	@export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$(CURDIR)/tests/tsan.supp"; \
	  build-tsan/tests/simulate_test --gtest_filter='Simulate.*:SimulateAcceptance.ClosedForms*' && \
	  build-tsan/tests/image_pose_test --gtest_filter='ImagePose.ThreadsKeepOrderAndResults:ImagePose.BadImages*' && \
	  build-tsan/tests/detect_real_test --gtest_filter='DetectReal.ThreadsKeepOrderAndResults'
# libFuzzer targets (clang, ASan + UBSan, the sanitize build's) on their seed corpora: every corpus
# input is replayed, then FUZZ_RUNS mutations run, for at most FUZZ_SECONDS each. New inputs go to
# build-asan/corpus/, crashes to build-asan/crash-* (then add them to tests/fuzz/corpus/ as
# regression_*). The outer timeout kills a run whose own limits cannot fire (seen: a run hung after
# its out-of-memory report).
# A target with a dictionary (tests/fuzz/<target>.dict: the image signatures) uses it: with it and
# the corpus's signature stubs, the pre-fix fuzz_image_detect found issue 16's 4-byte "RIFF" crash
# in 252 runs (2 s); without them, not in 16 509 runs (180 s).
FUZZ_RUNS ?= 2000
FUZZ_SECONDS ?= 120
FUZZ_SEED ?= 1  # fixed, so that a CI run is reproducible; FUZZ_SEED=0 lets libFuzzer pick one
FUZZ_TARGETS = design camera_file target_spec corners_file image_detect
FUZZ_DIR = $(SANITIZE_BUILD)
fuzz: deps
	@cmake -S . -B $(FUZZ_DIR) -G Ninja $(SANITIZE_CMAKE) >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$t; \
	  echo "fuzz_$$t: $(FUZZ_RUNS) runs, at most $(FUZZ_SECONDS) s"; \
	  timeout -k 10 $$(( $(FUZZ_SECONDS) + 120 )) $(FUZZ_DIR)/tests/fuzz/fuzz_$$t -seed=$(FUZZ_SEED) -runs=$(FUZZ_RUNS) \
	    -max_total_time=$(FUZZ_SECONDS) -max_len=16384 -rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=20 \
	    $$( [ -f tests/fuzz/$$t.dict ] && echo -dict=tests/fuzz/$$t.dict ) \
	    -artifact_prefix=$(FUZZ_DIR)/crash-$$t- $(FUZZ_DIR)/corpus/$$t tests/fuzz/corpus/$$t 2>$(FUZZ_DIR)/fuzz_$$t.log \
	    || { echo "fuzz_$$t failed (exit $$?):"; tail -40 $(FUZZ_DIR)/fuzz_$$t.log; exit 1; }; \
	  echo "fuzz_$$t: $$(grep -o 'Done [0-9]* runs in [0-9]* second(s)' $(FUZZ_DIR)/fuzz_$$t.log)"; \
	done
# Every benchmark, 3 repetitions, mrcal on the splined benchmark's views (bench/mrcal_splined.py),
# then docs/performance.md from their JSON (about 12 minutes).
BENCH_FLAGS = --benchmark_repetitions=3 --benchmark_format=json
bench: build
	@mkdir -p $(BUILD)/bench-results
	@for b in pose detect calibrate splined rig; do echo "$${b}_bench ..."; \
	  $(BUILD)/bench/$${b}_bench $(BENCH_FLAGS) --benchmark_out=$(BUILD)/bench-results/$$b.json >/dev/null || exit 1; done
	@echo "mrcal on splined_bench's views ..."
	@/usr/bin/python3 bench/mrcal_splined.py $(BUILD)/bench/splined_bench $(BUILD)/bench-results/mrcal.json
	@python3 bench/performance_md.py $(BUILD)/bench-results/pose.json $(BUILD)/bench-results/detect.json \
	  $(BUILD)/bench-results/calibrate.json $(BUILD)/bench-results/splined.json $(BUILD)/bench-results/mrcal.json \
	  docs/performance.md $(BUILD)/bench-results/rig.json
	@echo "docs/performance.md regenerated"
# docs/scale.md: pose and simulate throughput at 1 and 2 workers, shards, Dask (bench/scale.py).
scale: build
	@/usr/bin/python3 bench/scale.py $(BUILD) docs/scale.md
	@echo "docs/scale.md regenerated"
beyond-four-points: build
	@$(BUILD)/p4pcal compare-targets --config data/beyond_four_points.yaml --trials 4000 --threads $(JOBS) \
	  --markdown docs/beyond-four-points.md --svg docs/beyond-four-points.svg
seed-square-data: build
	@$(BUILD)/p4pcal render --config data/seed_square_table4.yaml --output-dir data/seed-square-table4 \
	  --blur 0.7 --prefix table4_ >/dev/null
install: build
	@cmake --install $(BUILD) --prefix $(or $(PREFIX),/usr/local)
# The Debian packages (CPack): build/p4pcal_<version>_<arch>.deb (the tool, the Python module, docs,
# examples) and build/libp4pcal-dev_<version>_<arch>.deb; install them with apt install ./<file>.
package: build
	@cd $(BUILD) && cpack -G DEB | tail -2
clean:
	rm -rf build build-asan build-tsan
