"""Reading an `imgiv run` epochs.csv (docs/architecture.md, the outputs): the '#' lines before its header (the ENU
origin) and its rows, for the plotting and scoring tools beside this file."""
import csv
import sys


class EpochsCsv:
    """fields: the column names; rows: one dict of text per epoch; comments: the '#' lines
    without their '# ' (the first is "ENU origin: ECEF X Y Z m, lat ... deg, lon ... deg, h ... m")."""

    def __init__(self, fields, rows, comments):
        self.fields, self.rows, self.comments = fields, rows, comments

    def origin(self):
        """The ENU origin line's text after "ENU origin: ", or None when the file has none."""
        for line in self.comments:
            if line.startswith("ENU origin: "):
                return line[len("ENU origin: "):]
        return None


def read_epochs_csv(path, required=()):
    """The epochs.csv at path; exits naming the file and the missing columns of `required`."""
    with open(path, newline="") as f:
        lines = f.readlines()
    comments = [line[1:].strip() for line in lines if line.startswith("#")]
    reader = csv.DictReader(line for line in lines if not line.startswith("#"))
    rows = list(reader)
    fields = list(reader.fieldnames or [])
    missing = set(required) - set(fields)
    if missing:
        sys.exit(f"{path}: not an `imgiv run` epochs.csv with {', '.join(sorted(missing))}")
    return EpochsCsv(fields, rows, comments)
