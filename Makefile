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

demo: $(STAMP)
	$(BIN)/tire_force_paper --out $(OUT)/paper
	$(BIN)/tire_force_fit --model modified_dugoff --reference magic_formula --sweep paper \
	  --fix mu0,friction_reduction,gx_quadratic_mu,gx_linear_mu --baseline dugoff \
	  --output $(OUT)/fit/modified_dugoff_paper_fit.yaml --report $(OUT)/fit/paper_fit.md \
	  --plot $(OUT)/fit/paper_fit.png > /dev/null
# A simulated car drives 25 s: accelerate, brake in a left turn, slalom; recorded as a real
# stack records it (/joint_states, /imu, /odom with sensor noise) plus the true slip, load and
# forces. Its tyre, the shipped car file with four scaling factors changed, is given to no
# compared model.
	$(BIN)/tire_force_make_bag $(OUT)/vehicle --scenario vehicle --overwrite
	$(BIN)/tire_force_estimate $(OUT)/vehicle $(OUT)/estimated \
	  --params-file config/vehicle_pair.yaml --overwrite
# Every model fitted to the first $(SPLIT) s of the drive (accelerating, braking in the turn).
	for model in $(DRIVE_FITS); do \
	  $(BIN)/tire_force_fit --model $$model --bag $(OUT)/estimated --until $(SPLIT) \
	    --output $(OUT)/fit/$${model}_drive_fit.yaml --report $(OUT)/fit/$${model}_drive_fit.md \
	    > /dev/null || exit 1; \
	done
# The estimates replayed through the live node with two model switches, then every model,
# fitted ones included, compared with the true forces on the part no fit has seen (the slalom),
# and over the whole drive (for the figure).
	$(BIN)/tire_force_replay $(OUT)/estimated $(OUT)/replayed \
	  --params-file config/tire_force_node.yaml \
	  --switch 9:dugoff --switch 17:modified_dugoff --overwrite
	$(BIN)/tire_force_compare $(OUT)/replayed --reference measured --from $(SPLIT) \
	  $(foreach m,$(DRIVE_FITS),--variant fitted_$(m)=$(OUT)/fit/$(m)_drive_fit.yaml) \
	  --variant paper_fitted_modified_dugoff=$(OUT)/fit/modified_dugoff_paper_fit.yaml \
	  --out $(OUT)/report
	$(BIN)/tire_force_compare $(OUT)/replayed --reference measured \
	  $(foreach m,$(DRIVE_FITS),--variant fitted_$(m)=$(OUT)/fit/$(m)_drive_fit.yaml) \
	  --out $(OUT)/report_drive > /dev/null
	@echo "Demo done. Every model on the unseen part ($(SPLIT) s on): $(OUT)/report/report.md;"
	@echo "the whole drive: $(OUT)/report_drive/report.md; plots: $(OUT)/report*/*.png;"
	@echo "bags: $(OUT)/vehicle (simulated), $(OUT)/estimated, $(OUT)/replayed (node outputs);"
	@echo "fits: $(OUT)/fit; paper: $(OUT)/paper"

test: $(STAMP)
	$(BIN)/python -m pytest test

clean:
	rm -rf $(VENV) build install log $(OUT)
