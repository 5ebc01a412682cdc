"""crlb.cli._common: the noise flags and the output helper shared by the command families."""

import argparse
import json

import pytest

from crlb.cli._common import add_noise_flags, emit, noise_components, noise_mixture
from crlb.noise import ExGaussian, Gaussian


def parse(*argv, alpha_many=False):
    p = argparse.ArgumentParser()
    add_noise_flags(p, alpha_many=alpha_many)
    p.add_argument("--json", action="store_true")
    return p.parse_args(list(argv))


def test_noise_flags_defaults_are_the_papers():
    args = parse()
    assert (args.alpha, args.sigma, args.tau, args.nlos) == (0.5, 1.0, 5.0, "exgaussian")
    assert parse(alpha_many=True).alpha == [0.5]
    assert parse("--alpha", "0.1", "0.9", alpha_many=True).alpha == [0.1, 0.9]


def test_gaussian_nlos_has_the_ex_gaussians_mean_and_variance():
    los, nlos = noise_components(parse("--sigma", "2", "--tau", "3", "--nlos", "gaussian"))
    exg = ExGaussian(2.0, tau=3.0)
    assert isinstance(los, Gaussian) and los.sigma == 2.0
    assert isinstance(nlos, Gaussian)
    assert nlos.mean == pytest.approx(exg.mean, rel=1e-15)  # 3 m
    assert nlos.var == pytest.approx(exg.var, rel=1e-15)  # 4 + 9 m^2


def test_noise_mixture_weights_los_by_alpha():
    m = noise_mixture(0.25, parse())
    assert m.weights == pytest.approx((0.25, 0.75), abs=0.0)


def test_emit_writes_json_or_text_with_one_final_newline(capsys):
    emit(parse("--json"), {"a": 1}, "ignored")
    assert json.loads(capsys.readouterr().out) == {"a": 1}
    emit(parse(), {"a": 1}, "text")
    assert capsys.readouterr().out == "text\n"
    emit(parse(), {}, "text\n")
    assert capsys.readouterr().out == "text\n"
