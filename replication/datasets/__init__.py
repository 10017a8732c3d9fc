"""This package's datasets: netCDF files with provenance, written atomically, reused by identity.

Five concepts, one module each (DESIGN.md, Datasets):

- :mod:`.atomic`: every write is a temporary file and a rename, never half-written;
- :mod:`.identity`: a run's spec hash and the fingerprint of the code that produces it;
- :mod:`.provenance`: the paper, commit and software versions a dataset records;
- :mod:`.netcdf`: the one writer and reader of the files (units, CF attributes, checksum);
- :mod:`.reuse`: whether a finished dataset is current, and computing it when it is not.

Everything a caller needs is importable from here.
"""

from .atomic import (
    MIN_FREE_BYTES,
    OutputError,
    check_links,
    check_output_dir,
    remove_stale_temporaries,
    write_atomic,
    write_text_atomic,
)
from .identity import (
    IDENTITY_CHANGE,
    canonical_json,
    code_fingerprint,
    code_text,
    legacy_spec,
    spec_hash,
)
from .inventory import ProvenanceRow, provenance_rows
from .netcdf import (
    CHECKSUM_ATTR,
    REQUIRED_ATTRS,
    STANDARD_NAMES,
    DatasetError,
    content_checksum,
    engine_of,
    read_dataset,
    spec_of,
    write_dataset,
)
from .provenance import (
    CONVENTIONS,
    PAPER_DOI,
    REFERENCES,
    git_commit,
    git_state,
    provenance_attrs,
    software_versions,
)
from .reuse import (
    carry_across,
    collecting_specs,
    dataset_problem,
    ensure_dataset,
    is_current,
    reuse_costly,
    unreadable_datasets,
)

__all__ = [
    "CHECKSUM_ATTR", "CONVENTIONS", "IDENTITY_CHANGE", "MIN_FREE_BYTES", "PAPER_DOI", "REFERENCES",
    "REQUIRED_ATTRS", "STANDARD_NAMES", "DatasetError", "OutputError", "ProvenanceRow",
    "canonical_json", "carry_across", "check_links", "check_output_dir", "collecting_specs",
    "code_fingerprint", "code_text",
    "content_checksum", "dataset_problem", "engine_of", "ensure_dataset", "git_commit",
    "git_state", "is_current", "legacy_spec", "provenance_attrs", "provenance_rows",
    "read_dataset", "remove_stale_temporaries", "reuse_costly", "software_versions", "spec_hash",
    "spec_of", "unreadable_datasets", "write_atomic", "write_dataset", "write_text_atomic",
]
