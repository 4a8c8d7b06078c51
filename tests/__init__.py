"""The test suite as one package (tests.design.test_fir, tests.helpers.ctools, ...):
pytest imports every test module by its dotted name under the repository root, so
module basenames may repeat across folders and no folder goes on sys.path."""
