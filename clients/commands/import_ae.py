"""``npst import-ae``: the thesis' own trained loss network (Keras HDF5) as the project's torch file.

    npst import-ae --h5 ../shared/data/npst3-original/trained-models/autoencoder.h5 [--out PATH]

The result is written outside the repository by default (~/.cache/npst/thesis-autoencoder.pt): it is the
thesis authors' data, like the takes, and is not committed. Use it with ``--autoencoder`` / ``--loss-network``.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

log = logging.getLogger(__name__)


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("import-ae", help="import the thesis' trained loss network (Keras HDF5)",
                                   description="Convert the thesis' Keras autoencoder.h5 (or encoder.h5) into the "
                                               "project's loss-network file. Needs h5py (the [thesis] extra).")
    parser.add_argument("--h5", type=Path, required=True, help="autoencoder.h5 or encoder.h5")
    parser.add_argument("--out", type=Path, help="default: ~/.cache/npst/thesis-autoencoder.pt")
    parser.add_argument("--robot-threshold-mm", type=float, default=300.0, help="RT, dividing the features")
    parser.set_defaults(handler=run_import_ae)
    return parser


def run_import_ae(args: argparse.Namespace) -> int:
    from policies.npst3.autoencoder import save_autoencoder
    from policies.npst3.keras_import import DEFAULT_IMPORT_PATH, autoencoder_from_keras, import_metadata

    try:
        if args.robot_threshold_mm <= 0:
            raise ValueError("--robot-threshold-mm must be positive")
        model = autoencoder_from_keras(args.h5, args.robot_threshold_mm)
        metadata = import_metadata(args.h5)
    except (ValueError, FileNotFoundError, RuntimeError) as error:
        log.error("%s", error)
        return 2
    out = args.out or DEFAULT_IMPORT_PATH
    save_autoencoder(model, out, metadata)
    print(f"wrote {out}: {model.encoder_conv.out_channels} channels, kernel {model.encoder_conv.kernel_size[0]}, "
          f"decoder {'imported' if metadata['has_decoder'] else 'not in the file (left at its initialisation)'}")
    return 0
