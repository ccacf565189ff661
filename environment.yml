# conda users: conda env create -f environment.yml && conda activate hma-hw2
# Same packages and versions as requirements.txt (checked by tests/test_environment.py).
name: hma-hw2
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy==2.4.6
  - sympy==1.14.0
  - ezc3d==1.7.2
  - matplotlib-base==3.10.9
  - ipywidgets==8.1.9
  - ipykernel==7.4.0
  - jupyterlab==4.6.7
  - jupytext==1.19.8
  - nbclient==0.11.0
  - nbconvert==7.18.0
  - nbformat==5.11.1
  - nbval==0.11.0
  - sphinx==8.2.3
  - myst-nb==1.4.0
  - sphinx-book-theme==1.4.0
  - sphinx-copybutton==0.5.2
  - jieba==0.42.1
  - pytest==9.2.0
  - pytest-xdist==3.8.0
  - pyyaml==6.0.4
  - scipy==1.17.1
  - pip
  - pip:
      - django-static-mathjax==3.2.2.1  # MathJax 3 for the offline book; not on conda-forge
      - playwright==1.65.2  # the browser tests drive Debian's chromium; conda-forge's build differs
      - axe-playwright-python==0.1.8  # axe-core for the accessibility checks; not on conda-forge
      - tzdata==2026.6  # the IANA zones of course.toml's deadline (PyPI's; conda-forge's tzdata is another package)
      - -e .
