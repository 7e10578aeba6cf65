# Two commands for a fresh machine (Debian, Python 3.11, pip):
#   make demo   set up .venv and run the main job
#   make test   set up .venv and run every test (unit, node over localhost DDS, packaging, lint)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

# DDS stays on this machine; a domain of our own unless the caller chose one.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 57

.PHONY: demo test clean

$(STAMP): setup.py setup.cfg package.xml requirements-ros.txt requirements-test.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[ros,test]'
	touch $(STAMP)

# The time (s from the start of the simulated drive) that splits it: fitted before, compared after.
SPLIT ?= 15
DRIVE_FITS := dugoff modified_dugoff magic_formula mf61
# mf61 is adapted to the car the standard way: its .tir file's scaling factors fitted.
FREE_mf61 := --free LMUX,LMUY,LKX,LKY
# The car's parameters (geometry, mass, yaw and wheel inertias): what a real car's user gives.
CAR := config/vehicle_pair.yaml
VARIANTS = $(foreach m,$(DRIVE_FITS),--variant fitted_$(m)=$(OUT)/fit/$(m)_drive_fit.yaml)

demo: $(STAMP)
	$(BIN)/tire_force_paper --out $(OUT)/paper
	$(BIN)/tire_force_fit --model modified_dugoff --reference magic_formula --sweep paper \
	  --fix mu0,friction_reduction,gx_quadratic_mu,gx_linear_mu --baseline dugoff \
	  --output $(OUT)/fit/modified_dugoff_paper_fit.yaml --report $(OUT)/fit/paper_fit.md \
	  --plot $(OUT)/fit/paper_fit.png > /dev/null
# A simulated car drives 25 s: accelerate, brake in a left turn, slalom; recorded as a real
# stack records it (/joint_states with the wheels' drive and brake torques as effort, /imu,
# /odom with sensor noise) plus the true slip, load and forces. Its tyre, the shipped car file
# with four scaling factors changed, is given to no compared model.
	$(BIN)/tire_force_make_bag $(OUT)/vehicle --scenario vehicle --overwrite
	$(BIN)/tire_force_estimate $(OUT)/vehicle $(OUT)/estimated --params-file $(CAR) --overwrite
# As on a real car, which has no tyre force sensors: every model fitted to the forces observed
# from the car's motion (axle lateral forces, driven and braked wheels' Fx) on the first
# $(SPLIT) s (accelerating, braking in the turn).
	$(foreach m,$(DRIVE_FITS),$(BIN)/tire_force_fit --model $(m) --bag $(OUT)/estimated \
	  --reference observed --params-file $(CAR) --until $(SPLIT) $(FREE_$(m)) \
	  --output $(OUT)/fit/$(m)_drive_fit.yaml --report $(OUT)/fit/$(m)_drive_fit.md \
	  --plot $(OUT)/fit/$(m)_drive_fit.png > /dev/null &&) true
# The estimates replayed through the live node with two model switches; then every model,
# fitted ones included, ranked against the observed forces on the part no fit has seen (the
# slalom).
	$(BIN)/tire_force_replay $(OUT)/estimated $(OUT)/replayed \
	  --params-file config/tire_force_node.yaml \
	  --switch 9:dugoff --switch 17:modified_dugoff --overwrite
	$(BIN)/tire_force_compare $(OUT)/replayed --reference observed --params-file $(CAR) \
	  --from $(SPLIT) $(VARIANTS) \
	  --variant paper_fitted_modified_dugoff=$(OUT)/fit/modified_dugoff_paper_fit.yaml \
	  --out $(OUT)/report
# Only now the simulator's true forces (W/measured_force): how good is the observed reference?
# The observed axle forces against the true forces' sums, the observed-force fits against the
# true forces on the unseen part, beside fits to the true forces themselves (the yardstick);
# and the whole drive against the true forces (for the figure).
	$(BIN)/tire_force_compare $(OUT)/replayed --reference observed --params-file $(CAR) \
	  --models '' --with-measured --out $(OUT)/truth/observed > /dev/null
	$(foreach m,$(DRIVE_FITS),$(BIN)/tire_force_fit --model $(m) --bag $(OUT)/estimated \
	  --until $(SPLIT) $(FREE_$(m)) --output $(OUT)/truth/fit/$(m)_true_fit.yaml \
	  > /dev/null &&) true
	$(BIN)/tire_force_compare $(OUT)/replayed --reference measured --from $(SPLIT) \
	  $(VARIANTS) $(foreach m,$(DRIVE_FITS),--variant true_fitted_$(m)=$(OUT)/truth/fit/$(m)_true_fit.yaml) \
	  --out $(OUT)/truth/models
	$(BIN)/tire_force_compare $(OUT)/replayed --reference measured $(VARIANTS) \
	  --out $(OUT)/report_drive > /dev/null
	@echo "Demo done. Every model ranked against the observed forces on the unseen part"
	@echo "($(SPLIT) s on): $(OUT)/report/report.md; how good the observed reference is, by the"
	@echo "simulator's true forces: $(OUT)/truth/observed/report.md (observed against true sums),"
	@echo "$(OUT)/truth/models/report.md (observed-force fits against the true forces); the whole"
	@echo "drive: $(OUT)/report_drive/report.md; bags: $(OUT)/vehicle (simulated), $(OUT)/estimated,"
	@echo "$(OUT)/replayed (node outputs); fits: $(OUT)/fit, $(OUT)/truth/fit; paper: $(OUT)/paper"

# Two processes (pytest-xdist), a test module each at a time: the colcon user's suite (the
# packaging test, first) runs beside the rest of the suite, so `make test` takes about as long
# as one suite, and every run is a run beside another suite.
test: $(STAMP)
	$(BIN)/python -m pytest test -n 2 --dist loadscope --no-loadscope-reorder

clean:
	rm -rf $(VENV) build install log $(OUT)
