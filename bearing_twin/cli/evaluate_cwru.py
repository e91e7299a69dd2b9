"""`bearing-twin evaluate-cwru [DIR]`: `evaluate` on the CWRU development subset (the default folder)."""
from bearing_twin.cli import evaluate

HELP = ('evaluate the fault analysis on the CWRU records of DIR (default ../shared/data/cwru) against its '
        'catalog.csv')


def add_arguments(p):
    evaluate.add_arguments(p, default_dir='../shared/data/cwru')


run = evaluate.run
