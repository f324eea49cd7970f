"""Studies and benchmark harnesses (``make bench``), kept out of the installed packages: run from the repository
root as ``python -m bench.<study>``. Nothing in codegen/, hkd/ or sim/ imports from here."""
