"""The FMU tests drive FMUs through the orchestrator's low-level layer."""

from orchestrator.master import FMUInstance


class Instance(FMUInstance):
    """An FMUInstance initialized on creation, with dict-style set and list get."""

    def __init__(self, path, name="instance", parameters=None, start_time=0.0, initialize=True):
        super().__init__(path, name)
        self.start_time = start_time
        if initialize:
            self.initialize(parameters or {})

    def initialize(self, parameters):
        self.initialization = super().initialize(self.start_time, None, parameters)

    def set(self, values):
        self.set_values(values)

    def get(self, names):
        return self.get_values(names)
