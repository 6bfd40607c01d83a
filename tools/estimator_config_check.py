#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Compare ``estimator-config``'s files with the EuRoC examples the stacks ship.

Give the folder of a clone of each stack (any you have); every file pair is read with the
parser the stack uses (OpenCV FileStorage for the YAML, JSON for Basalt) and the keys are
compared at every level: keys the example has that ours lacks, and keys ours adds. Exit 1
where ours lacks one.

    git clone https://github.com/rpng/open_vins && git -C open_vins checkout v2.7
    python tools/estimator_config_check.py OUT --openvins open_vins
        [--orbslam3 ORB_SLAM3] [--vins VINS-Fusion] [--basalt basalt]

OUT is a dataset with two cameras (the stereo examples) or one (the mono ones).
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# stack -> (our file, the example's path in the stack's repository) for mono / stereo
PAIRS = {
    'openvins': [('estimator_config.yaml', 'config/euroc_mav/estimator_config.yaml'),
                 ('kalibr_imu_chain.yaml', 'config/euroc_mav/kalibr_imu_chain.yaml'),
                 ('kalibr_imucam_chain.yaml', 'config/euroc_mav/kalibr_imucam_chain.yaml')],
    'orbslam3': [('orbslam3.yaml', 'Examples/Monocular-Inertial/EuRoC.yaml')],
    'vins-fusion': [('vins_config.yaml', 'config/euroc/euroc_stereo_imu_config.yaml'),
                    ('cam0_pinhole.yaml', 'config/euroc/cam0_pinhole.yaml')],
    'basalt': [('basalt_calib.json', 'data/euroc_ds_calib.json')],
}


# example keys ours leaves out on purpose: ORB-SLAM3's optional resize, the example's
# double-sphere lens (ours writes our model's keys) and its measured vignetting
OPTIONAL = {'Camera.newWidth', 'Camera.newHeight', 'value0.intrinsics.[].intrinsics.xi',
            'value0.intrinsics.[].intrinsics.alpha', 'value0.vignette.[].value0',
            'value0.vignette.[].value1', 'value0.vignette.[].value2'}


def _tree(path: Path) -> dict:
    """Every key path of a file, as its stack reads it."""
    if path.suffix == '.json':
        return _json_keys(json.loads(path.read_text()), '')
    import cv2
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    if not fs.isOpened():
        raise SystemExit(f'{path}: OpenCV FileStorage cannot read it')
    return _node_keys(fs.root(), '')


def _node_keys(node, prefix: str) -> dict:
    out = {}
    for key in node.keys():
        child = node.getNode(key)
        out[prefix + key] = True
        if child.isMap() and not (child.getNode('rows').isInt() and child.getNode('dt')
                                  .isString()):
            out.update(_node_keys(child, prefix + key + '.'))
    return out


def _json_keys(value, prefix: str) -> dict:
    out = {}
    if isinstance(value, dict):
        for key, child in value.items():
            out[prefix + key] = True
            out.update(_json_keys(child, prefix + key + '.'))
    elif isinstance(value, list) and value and isinstance(value[0], dict):
        out.update(_json_keys(value[0], prefix + '[].'))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('out', type=Path, help='a dataset folder')
    for stack in PAIRS:
        parser.add_argument(f'--{stack.split("-")[0]}', dest=stack, type=Path,
                            metavar='CLONE', help=f'a clone of {stack}')
    args = parser.parse_args()
    from uw_dataset.cli.main import main as cli
    lacking = 0
    with tempfile.TemporaryDirectory() as tmp:
        for stack, pairs in PAIRS.items():
            clone = vars(args).get(stack)
            if clone is None:
                continue
            ours_dir = Path(tmp) / stack
            if cli(['-q', 'estimator-config', str(args.out), '--for', stack, '-o',
                    str(ours_dir)]) != 0:
                return 2
            for ours, example in pairs:
                mine, theirs = _tree(ours_dir / ours), _tree(Path(clone) / example)
                missing = sorted(set(theirs) - set(mine) - OPTIONAL)
                left = sorted((set(theirs) - set(mine)) & OPTIONAL)
                extra = sorted(set(mine) - set(theirs))
                lacking += len(missing)
                print(f'{stack} {ours} vs {example}: {len(theirs)} keys; missing '
                      f'{missing or "none"} (left out on purpose: {left or "none"}); ours '
                      f'adds {extra or "nothing"}')
    return 1 if lacking else 0


if __name__ == '__main__':
    sys.exit(main())
