"""The environment every vessel sails in: an ocean current and a wind, as one system."""

from pydrake.systems.framework import LeafSystem

from usv_drake.model.environment import EnvironmentParams, environment_at

#: The environment output: ``[current_x, current_y, wind_x, wind_y]`` (m/s, world frame).
ENVIRONMENT_SIZE = 4


class Environment(LeafSystem):
    """Publishes the current and the wind; one instance feeds every plant and autopilot.

    The output is a function of time alone (no state, no inputs), so it can be evaluated
    any number of times; plants sample it at their update times and hold it over the
    control period.

    Ports:
        environment (output, 4): ``[current_x, current_y, wind_x, wind_y]`` (m/s).

    Args:
        params: The environment.
    """

    def __init__(self, params: EnvironmentParams):
        super().__init__()
        self._params = params
        self.environment_port = self.DeclareVectorOutputPort(
            "environment",
            ENVIRONMENT_SIZE,
            self._calc_environment,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _calc_environment(self, context, output) -> None:
        output.set_value(environment_at(self._params, context.get_time()))
