# make results: regenerate every result from the study files (resumable: finished cases are
# skipped; delete results/<study>/ to recompute one). make test: the test suite.
PY ?= python
RUN = $(PY) -m rotordesign run
JOBS ?= 2
# results/paper holds the calibrated rotor's Campbell diagram and linear FRCs (paper Figs. 3-7)
PAPER = studies/paper_campbell.yaml studies/paper_linear.yaml
# every other study file; studies/paper_rotor.yaml is a model file (the runner skips it)
STUDIES = $(filter-out $(PAPER) studies/paper_rotor.yaml,$(sort $(wildcard studies/*.yaml)))

.PHONY: results test lint
results:
	$(RUN) $(PAPER) --out results/paper --jobs $(JOBS)
	$(RUN) $(STUDIES) --out results --jobs $(JOBS)
	$(PY) -m rotordesign.study.crosscheck "results/sfd_support2_hb/cases/C=1.6e-05__mu=0.02976" \
		results/sweep_sfd_support2/cases/base results/sweep_sfd_support2

test:
	$(PY) -m pytest -q

lint:
	ruff check . && ruff format --check .
