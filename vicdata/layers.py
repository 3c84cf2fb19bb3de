"""The package's layers, bottom first: a module imports only from its own layer or below.

``tests/test_layers.py`` reads every import of every module (those inside functions too, and
the module paths named in strings that are imported by name: the CLI's command table, the
package's lazy attributes, the gymnasium entry point) and checks it against this list. Imports
inside functions are kept only for the optional dependencies of :data:`vicdata.extras.EXTRAS`
(installed with an extra, imported where a feature needs them).

Each layer is a list of module prefixes; a module belongs to the layer of its longest matching
prefix. This module imports nothing, so that everything may read it.
"""

LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("base", ("vicdata.version", "vicdata.layers", "vicdata.errors", "vicdata.documents", "vicdata.config",
              "vicdata.extras", "vicdata.executor", "vicdata.outputs", "vicdata.data.home", "vicdata.policies.base")),
    ("surfaces", ("vicdata.surfaces",)),
    ("control", ("vicdata.control", "vicdata.evaluation.metrics")),
    ("features", ("vicdata.features",)),
    ("sim", ("vicdata.sim",)),
    ("figures", ("vicdata.plotting",)),
    ("data", ("vicdata.data",)),
    ("policies", ("vicdata.policies",)),
    ("learn", ("vicdata.learn",)),
    ("applications", ("vicdata.generate", "vicdata.evaluation", "vicdata.flight", "vicdata.deploy",
                      "vicdata.rollout")),
    ("study", ("vicdata.study",)),
    ("interface", ("vicdata.cli", "vicdata.api", "vicdata")),
)
"""Bottom first. ``vicdata.evaluation.metrics`` (the task's three criteria per episode) sits with
the controller and its reward, below everything that scores episodes, learning included. ``vicdata`` itself (the package's ``__init__``: ``vicdata.load_dataset``,
``vicdata.Student``) is the top, with the command line."""


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of the layer ``module`` (a dotted name) belongs to."""
    best, index = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, index = len(p), i
    if index is None:
        raise KeyError(f"{module}: in no layer of vicdata.layers.LAYERS")
    return index


def layer_name(module: str) -> str:
    return LAYERS[layer_of(module)][0]
