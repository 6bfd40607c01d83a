# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ROS 2 package anatomy: package.xml, setup.cfg, colcon build, flake8."""
from __future__ import annotations

import configparser
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MESSAGE_PACKAGES = {'rclpy', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'nav_msgs', 'tf2_msgs',
                    'rosgraph_msgs', 'builtin_interfaces'}


def test_package_xml_is_format_3_with_ros_dependencies():
    root = ET.parse(ROOT / 'package.xml').getroot()
    assert root.tag == 'package' and root.get('format') == '3'
    assert root.findtext('name') == 'uw_dataset'
    assert root.find('export/build_type').text == 'ament_python'
    depends = {e.text for e in root.findall('exec_depend')}
    assert MESSAGE_PACKAGES <= depends


def test_setup_cfg_installs_scripts_where_ros2_run_looks():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / 'setup.cfg')
    assert cfg['develop']['script_dir'] == '$base/lib/uw_dataset'
    assert cfg['install']['install_scripts'] == '$base/lib/uw_dataset'
    assert (ROOT / 'resource' / 'uw_dataset').exists()


COLCON = shutil.which('colcon') or shutil.which('colcon', path=str(Path(sys.executable).parent))


@pytest.mark.skipif(COLCON is None,
                    reason='colcon not installed (pip install colcon-common-extensions)')
def test_colcon_build_installs_the_ros_layout(tmp_path):
    colcon = COLCON
    ws = tmp_path / 'ws'
    (ws / 'src').mkdir(parents=True)
    src = ws / 'src' / 'uw_dataset'
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'build', 'install', 'log', '__pycache__', '*.egg-info', 'out'))
    proc = subprocess.run([colcon, 'build', '--base-paths', 'src'], cwd=ws,
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    install = ws / 'install' / 'uw_dataset'
    for exe in ('uw-dataset', 'waypoint_publisher', 'vehicle_simulator', 'imu_simulator',
                'pressure_simulator', 'camera_publisher', 'recorder'):
        assert (install / 'lib' / 'uw_dataset' / exe).exists(), exe
    assert (install / 'share' / 'uw_dataset' / 'launch' / 'simulate.launch.py').exists()
    assert (install / 'share' / 'uw_dataset' / 'package.xml').exists()
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'uw_dataset').exists()
    assert (install / 'share' / 'uw_dataset' / 'config' / 'demo.yaml').exists()


def test_flake8_clean():
    pytest.importorskip('flake8')
    proc = subprocess.run([sys.executable, '-m', 'flake8', 'uw_dataset', 'test', 'tools',
                           'launch', 'setup.py'], cwd=ROOT, capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_docstrings_follow_pep257_as_ament_checks_them():
    pytest.importorskip('pydocstyle')
    proc = subprocess.run([sys.executable, '-m', 'pydocstyle', '--convention=pep257',
                           '--add-ignore=D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404',
                           'uw_dataset', 'test', 'tools', 'launch', 'setup.py'],
                          cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy_finds_no_type_errors_in_the_package():
    """mypy at the strictness of setup.cfg [mypy] (check_untyped_defs) on uw_dataset/."""
    pytest.importorskip('mypy')
    proc = subprocess.run([sys.executable, '-m', 'mypy', '--config-file', 'setup.cfg'],
                          cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.parametrize('layer', ['base', 'core', 'io'])
def test_the_lower_layers_pass_mypy_strict(layer):
    """base/, core/ and io/ under ``mypy --strict`` (docs/development.md: what remains)."""
    pytest.importorskip('mypy')
    proc = subprocess.run([sys.executable, '-m', 'mypy', '--strict', '--ignore-missing-imports',
                           '--follow-imports=silent', f'uw_dataset/{layer}'],
                          cwd=ROOT, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (ROOT / 'uw_dataset' / 'py.typed').exists()


def test_every_source_file_carries_the_license_header():
    folders = ('uw_dataset', 'test', 'tools', 'launch')
    missing = [str(p.relative_to(ROOT)) for d in folders for p in (ROOT / d).rglob('*.py')
               if 'Copyright 2026 uw_dataset developers' not in p.read_text()[:300]]
    assert missing == []


# import name -> package.xml exec_depend (rosdep key), or None: PyPI only, in docs/ros.md
NODE_IMPORTS = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
                'cv2': 'python3-opencv', 'numba': 'python3-numba',
                'rosbags': 'python3-rosbags-pip',
                'trimesh': 'python3-trimesh-pip', 'rtree': 'python3-rtree', 'rclpy': 'rclpy',
                'rcl_interfaces': 'rcl_interfaces', 'mcap': None, 'mcap_ros2': None,
                'zstandard': None, 'lz4': None, 'OpenEXR': None, 'embreex': None,
                # the message packages the nodes import their classes from
                **{pkg: pkg for pkg in ('builtin_interfaces', 'std_msgs', 'geometry_msgs',
                                        'sensor_msgs', 'nav_msgs', 'rosgraph_msgs',
                                        'trajectory_msgs', 'marine_acoustic_msgs')}}
PIP_NAMES = {'mcap': 'mcap', 'mcap_ros2': 'mcap-ros2-support', 'zstandard': 'zstandard',
             'lz4': 'lz4', 'OpenEXR': 'OpenEXR', 'embreex': 'embreex'}


def _node_closure() -> set[str]:
    """Top-level third-party names imported anywhere in the modules the nodes reach."""
    import ast
    found, seen = set(), set()
    stack = [f'uw_dataset.nodes.{p.stem}' for p in (ROOT / 'uw_dataset' / 'nodes').glob('*.py')]
    while stack:
        name = stack.pop()
        path = ROOT / Path(*name.split('.'))
        if path.with_suffix('.py').exists():
            path = path.with_suffix('.py')
        else:
            path = path / '__init__.py'
        if name in seen or not path.exists():
            continue
        seen.add(name)
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] + [f'{node.module}.{a.name}' for a in node.names] \
                if isinstance(node, ast.ImportFrom) and node.module else []
            for full in names:
                parts = full.split('.')
                if parts[0] == 'uw_dataset':
                    stack += ['.'.join(parts[:i]) for i in range(2, len(parts) + 1)]
                elif parts[0] not in sys.stdlib_module_names:
                    found.add(parts[0])
    return found


def test_every_module_the_nodes_import_is_a_declared_dependency():
    """A rosdep + colcon user gets each import from package.xml or the documented pip line."""
    from uw_dataset.nodes import MESSAGE_PACKAGES
    declared = {e.text for e in ET.parse(ROOT / 'package.xml').getroot().iter('exec_depend')}
    imports = _node_closure()
    assert imports - set(NODE_IMPORTS) == set(), 'a new import: map it in NODE_IMPORTS'
    assert {'numpy', 'rclpy', 'rosbags', 'mcap', 'cv2'} <= imports    # the walk is not blind
    for name in sorted(imports):
        if NODE_IMPORTS[name] is not None:
            assert NODE_IMPORTS[name] in declared, name
    pip_line = next(line for line in (ROOT / 'docs' / 'ros.md').read_text().splitlines()
                    if line.startswith('pip install mcap'))
    assert {PIP_NAMES[n] for n in imports if NODE_IMPORTS[n] is None} <= set(pip_line.split())
    assert set(MESSAGE_PACKAGES) | {'marine_acoustic_msgs'} <= declared
