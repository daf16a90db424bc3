# The two commands of the README: `make demo` and `make test`.
# Each sets up what it needs (system libraries, .venv, npm packages) and is
# fast when run again.
PY      ?= python3
VENV    := .venv
VPY     := $(VENV)/bin/python
STAMPS  := .stamps
DEMO_OUT ?= out/demo.png
SHELL   := /bin/bash
.SHELLFLAGS := -o pipefail -c
# pip on these machines warns about configured local indexes that do not exist; keep the rest
PIPLOG  := 2>&1 | { grep -v 'is ignored: it is neither a file nor a directory' || true; }

.PHONY: demo test system-runtime system-test clean

demo: $(STAMPS)/system-runtime $(STAMPS)/venv-core
	@echo "make demo: rendering the shipped spot cow in the cel style ..."
	@$(VENV)/bin/toonshade render --example spot --style cel --ssaa 2 -o $(DEMO_OUT)
	@echo "make demo: done. Run toonshade as $(VENV)/bin/toonshade, or after 'source $(VENV)/bin/activate' as toonshade"

test: $(STAMPS)/system-test $(STAMPS)/venv $(STAMPS)/npm
	@$(VENV)/bin/ruff check --quiet src tests bench examples
	@$(VPY) -m pytest -q

$(STAMPS)/system-runtime: scripts/system-deps.sh
	@scripts/system-deps.sh runtime
	@mkdir -p $(STAMPS) && touch $@

$(STAMPS)/system-test: scripts/system-deps.sh
	@scripts/system-deps.sh test
	@mkdir -p $(STAMPS) && touch $@

$(VPY):
	@$(PY) -m venv $(VENV)
	@$(VPY) -m pip install -q --upgrade pip $(PIPLOG)

# the demo: the package alone (numpy, moderngl, Pillow, trimesh, click...)
$(STAMPS)/venv-core: pyproject.toml | $(VPY)
	@echo "make demo: installing toonshade into $(VENV) (the package alone; make test adds the extras) ..."
	@$(VPY) -m pip install -q -e . $(PIPLOG)
	@mkdir -p $(STAMPS) && touch $@

# the tests: the package, the studio, notebook and ray extras and the test tools
$(STAMPS)/venv: pyproject.toml | $(VPY)
	@echo "make test: installing toonshade with the studio, notebook, ray, cad and test extras into $(VENV) ..."
	@$(VPY) -m pip install -q -e '.[test,studio,notebook,ray,cad]' $(PIPLOG)
	@mkdir -p $(STAMPS) && touch $@ $(STAMPS)/venv-core

$(STAMPS)/npm: tests/js/package.json
	@cd tests/js && npm install --no-audit --no-fund --silent
	@mkdir -p $(STAMPS) && touch $@

clean:
	rm -rf $(VENV) $(STAMPS) tests/js/node_modules
