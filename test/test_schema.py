# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The scenario schema: taken from the parser, described in full, checked by jsonschema."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import yaml

from uw_dataset.cli.main import main
from uw_dataset.config.schema import keys, schema_json, schema_markdown

ROOT = Path(__file__).resolve().parents[1]


def test_every_key_the_parser_reads_is_described():
    found = keys()
    assert len(found) > 150
    assert [path for path, key in found.items() if not key.description] == []
    assert found['sequence.id'].required and found['waypoints.poses'].required
    assert found['rates.sim_hz'].default == 1000 and found['rates.sim_hz'].kinds == {'integer'}


def test_the_docs_hold_the_current_schema(capsys):
    """docs/scenario.md and docs/scenario.schema.json are what the commands print now."""
    assert main(['schema', '--markdown']) == 0
    assert capsys.readouterr().out == (ROOT / 'docs' / 'scenario.md').read_text(), \
        'run: uw-dataset schema --markdown > docs/scenario.md'
    assert main(['schema', '--json']) == 0
    assert capsys.readouterr().out == (ROOT / 'docs' / 'scenario.schema.json').read_text(), \
        'run: uw-dataset schema --json > docs/scenario.schema.json'
    assert schema_markdown().count('\n## ') >= 10


def test_json_schema_accepts_the_bundled_scenarios_and_refuses_typos():
    jsonschema = pytest.importorskip('jsonschema')
    schema = json.loads(schema_json())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for path in sorted((ROOT / 'config').glob('*.yaml')):
        errors = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
        assert errors == [], path.name
    demo = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    typo = copy.deepcopy(demo)
    typo['sequence']['duraton_s'] = 3
    assert any("'duraton_s' was unexpected" in e.message for e in validator.iter_errors(typo))
    wrong = copy.deepcopy(demo)
    wrong['rates'] = {'sim_hz': 1000.5}
    assert any('integer' in e.message for e in validator.iter_errors(wrong))
    several = {'sequence': demo['sequence'],
               'vehicles': [{'id': '0', 'waypoints': demo['waypoints']},
                            {'id': 1, 'waypoints': demo['waypoints'], 'sensors': {
                                'imu': [{'mount': {'rotation': {'rpy_rad': [0, 0, 1]}}}]}}]}
    assert [e.message for e in validator.iter_errors(several)] == []
