"""The examples run as tests (ctest python_examples); each file is what a test engineer writes."""
