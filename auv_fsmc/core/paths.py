"""Where the package's config files are: the installed share/auv_fsmc/config of a
colcon install (ament index) or a pip install (the environment's share/, where setup.py's
data_files go), else the source tree's config/ (editable installs)."""
import sys
from pathlib import Path

_SOURCE_CONFIG = Path(__file__).resolve().parents[2] / "config"


def config_dir():
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        try:
            share = Path(get_package_share_directory("auv_fsmc")) / "config"
            if share.is_dir():
                return share
        except (PackageNotFoundError, OSError, ValueError):
            pass
    except ImportError:
        pass
    pip_share = Path(sys.prefix) / "share" / "auv_fsmc" / "config"
    if pip_share.is_dir() and not _SOURCE_CONFIG.is_dir():
        return pip_share
    return _SOURCE_CONFIG


def resolve_config(path):
    """An absolute path as given; a relative one under config_dir() unless it exists as given."""
    p = Path(path).expanduser()
    if p.is_absolute() or p.exists():
        return p
    return config_dir() / p


def default_params_file():
    return config_dir() / "paper.yaml"
