import dataclasses

import numpy as np
import pytest

from flight_systems.models import load_model


@pytest.fixture(scope="session")
def params():
    """The bundled Anna's hummingbird."""
    return load_model("anna_hummingbird")


@pytest.fixture(scope="session")
def flat_pitch_params(params):
    """Pure harmonic stroke: pitch held at π/2 (wing edge-on), no deviation, no twist."""
    k = dataclasses.replace(params.kinematics, aoa_downstroke=np.pi / 2,
                            aoa_upstroke=np.pi / 2, tip_twist=0.0, deviation_amplitude=0.0)
    return params.replace(kinematics=k)


@pytest.fixture
def model_copy(tmp_path, params):
    """A writable copy of the bundled model folder; returns (folder, sdf path)."""
    import shutil
    d = tmp_path / params.name
    shutil.copytree(params.directory, d)
    return d, d / params.sdf_file
