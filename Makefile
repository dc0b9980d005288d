# Everything a fresh clone needs: `make demo`, `make test`, `make bench`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench studies browser clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/exoopt run configs/hip_pea_gait.yaml

test: $(STAMP) browser
	$(BIN)/python -m pytest

# The report test renders the HTML report in headless Chromium (Debian's package);
# install it where it is missing and apt-get can (as root). Without it that one test is skipped.
browser:
	@[ -x /usr/bin/chromium ] || [ "$$(id -u)" != 0 ] || ! command -v apt-get >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) || \
	  echo "warning: chromium could not be installed; the HTML screenshot test will be skipped" >&2

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

studies: $(STAMP)
	$(BIN)/python studies/build.py

clean:
	rm -rf $(VENV) results/*/
