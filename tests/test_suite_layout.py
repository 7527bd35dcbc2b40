"""The suite's own layout: tests that must share a worker do (``make test`` runs ``--dist loadgroup``)."""

import pytest


@pytest.mark.xdist_group("book")
def test_a_grouped_test_carries_its_group_in_its_node_id(request):
    """xdist sends tests to workers by the ``@group`` suffix of their node ids; without it the
    chapters run once per worker (see ``pytest_collection_modifyitems`` in conftest.py)."""
    if not getattr(request.config.option, "loadgroup", False):
        pytest.skip("only meaningful under pytest-xdist's --dist loadgroup")
    assert request.node.nodeid.endswith("@book")
