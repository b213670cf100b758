# Mien: the two commands of the README.
#   make run   - set up .venv if needed, then the editor on the bundled sample photo
#                (without a display: the headless demo instead)
#   make test  - set up what the tests need (on Debian as root: xvfb xauth xdotool) and run the suite

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test venv system-packages clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,cluster]'
	@touch $(STAMP)

venv: $(STAMP)

# Dear PyGui needs libX11 even to import; the GUI tests need Xvfb and xdotool.
system-packages:
	@if command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	  if ! command -v Xvfb >/dev/null 2>&1 || ! command -v xdotool >/dev/null 2>&1 || ! command -v xauth >/dev/null 2>&1; then \
	    echo "installing xvfb xauth xdotool (apt-get)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends xvfb xauth xdotool >/dev/null; \
	  fi; \
	elif ! command -v Xvfb >/dev/null 2>&1; then \
	  echo "note: Xvfb not found and cannot install it here; GUI tests will be skipped"; \
	fi

run: $(STAMP)
	$(PY) -m app run

test: $(STAMP) system-packages
	$(PY) -m pytest -q

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
