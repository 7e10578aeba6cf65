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

demo: $(STAMP)
	$(BIN)/tire_force_paper --out $(OUT)/paper
	$(BIN)/tire_force_fit --model modified_dugoff --reference magic_formula --sweep paper \
	  --fix mu0,friction_reduction,gx_quadratic_mu,gx_linear_mu --baseline dugoff \
	  --output $(OUT)/fit/modified_dugoff_paper_fit.yaml --report $(OUT)/fit/paper_fit.md \
	  --plot $(OUT)/fit/paper_fit.png > /dev/null
# A drive (braking in a turn, 4 wheels), "measured" by the MF 6.1 tire plus 50 N of noise,
# replayed through the live node with two model switches, then every model compared.
	$(BIN)/tire_force_make_bag $(OUT)/drive --scenario drive --measured mf61 --noise 50 \
	  --overwrite
	$(BIN)/tire_force_replay $(OUT)/drive $(OUT)/replayed \
	  --params-file config/tire_force_node.yaml \
	  --switch 7:dugoff --switch 13:modified_dugoff --overwrite
	$(BIN)/tire_force_compare $(OUT)/replayed --reference measured \
	  --variant fitted_modified_dugoff=$(OUT)/fit/modified_dugoff_paper_fit.yaml \
	  --out $(OUT)/report
	@echo "Demo done. Comparison report: $(OUT)/report/report.md, plots: $(OUT)/report/*.png;"
	@echo "bags: $(OUT)/drive (made), $(OUT)/replayed (node outputs); paper: $(OUT)/paper;"
	@echo "fit: $(OUT)/fit"

test: $(STAMP)
	$(BIN)/python -m pytest test

clean:
	rm -rf $(VENV) build install log $(OUT)
