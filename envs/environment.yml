# Conda environment for users who prefer conda: Python from conda, everything else
# pinned in requirements-cpu.txt. Create with:
#   conda env create -f envs/environment.yml && conda activate quadpush
#   pip install --no-deps -e .
name: quadpush
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements-cpu.txt
