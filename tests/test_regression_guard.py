"""Refactoring regression guard, not validation.

These tests pin the exact bits of a few short runs, so that a change meant
to leave the numbers alone (moving code, restructuring the step) is shown
to do so. They say nothing about whether the numbers are right: that is
what the validation and numerics tests are for. A change that is meant to
alter results (new physics, another default) re-records the values with
``python tests/test_regression_guard.py``, which prints the table below.

Each case records a SHA-256 of the raw bytes of every state array after
the run and of the rates of its last evaluation, and a few numbers as
exact float reprs, so that a failure shows how large the change is.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import dropsph
from dropsph import scenes

A = 0.05715


def _impact():
    # the main job's scene (run_impact builds it with the builder defaults),
    # relaxed afresh so the relaxation (damping pass) is covered too
    # and stepped through the first contact with the wall
    return scenes.drop_impact(dim=2, we=483, resolution=16, relax_cache=False), 300


CASES = {
    "drop_impact_2d": _impact,
    "dam_break": lambda: (scenes.dam_break(dx=A / 16), 200),
    "dam_break_pec": lambda: (scenes.dam_break(dx=A / 16, integrator="pec"), 200),
    "dam_break_kdk": lambda: (scenes.dam_break(dx=A / 16, integrator="kdk"), 200),
    # classic flux, energy equation, Monaghan-Cleary viscosity, XSPH with
    # the energy-consistent force, shifting, Shepard
    "dam_break_classic_switches": lambda: (
        scenes.dam_break(dx=A / 16, formulation="classic", energy=True, viscosity=1e-3,
                         viscosity_model="monaghan_cleary", xsph=0.3, xsph_energy_consistent=True,
                         surface_tension=0.0728, surface_tension_model="iif_paper", shepard_every=7,
                         shifting=0.5, gradient_correction=True), 100),
    "oscillating_drop_csf": lambda: (
        scenes.oscillating_drop(dim=2, dx=1e-3 / 10, surface_tension_model="csf"), 150),
    # 3D: the impact without relaxation (3x3 correction matrices, 3D walls)
    "drop_impact_3d": lambda: (scenes.drop_impact(dim=3, resolution=8, relax=False), 40),
}


def _fingerprint(make):
    scene, steps = make()
    sim = dropsph.Simulation(scene)
    sim.step(steps)
    arrays = {name: np.ascontiguousarray(getattr(sim, name))
              for name in ("positions", "velocities", "densities", "pressures")}
    if sim.energies is not None:
        arrays["energies"] = np.ascontiguousarray(sim.energies)
    # the rates of the last evaluation too: a rate of -0.0 instead of +0.0
    # leaves the state unchanged but would show a changed summation
    acc, drho, de, xsph, _ = sim._engine.cached_rates()
    for name, r in (("acc", acc), ("drho", drho), ("de", de), ("xsph", xsph)):
        arrays["rate_" + name] = np.ascontiguousarray(np.asarray(r, dtype=np.float64))
    digest = {name: hashlib.sha256(a.tobytes()).hexdigest() for name, a in arrays.items()}
    numbers = {
        "time": repr(float(sim.time)),
        "steps": int(sim.steps),
        "x0": repr(float(arrays["positions"][0, 0])),
        "v_last": repr(float(arrays["velocities"][sim.n_fluid - 1, -1])),
        "rho_sum": repr(float(np.sum(arrays["densities"][: sim.n_fluid]))),
        "kinetic": repr(float(sim.kinetic_energy())),
    }
    return digest, numbers


EXPECTED = {'dam_break': ({'densities': 'dcab0b5fb7642eb0cbcd3e09fa81d801c251a11fcb8b29d03e2ac2d833f33dac',
                'positions': '03110a7ee7c59c4c35e1cea8975c98f47e676f24462dcd1a83846210d1b4dc27',
                'pressures': 'c804237b9975eb1357f6831a8fbd97c303b428d42426e88523e6011633ead211',
                'rate_acc': '024a8e8f624e114dbf63249311f444246134158c612dc41d08ac30f9ef05ece1',
                'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                'rate_drho': '7f1bba5c821a4d1aa0e6c171e339bfebcbecef39d980a1f4ad705ffdfa54ed69',
                'rate_xsph': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                'velocities': '565b642d82443b8956387ab0b69f35973e948ef359dd466efa00ab3d25138234'},
               {'kinetic': '0.027486941950942874',
                'rho_sum': '512224.25851849775',
                'steps': 200,
                'time': '0.010885653506089514',
                'v_last': '-0.10464096873975402',
                'x0': '0.001937535063322966'}),
 'dam_break_classic_switches': ({'densities': '601bc9238f4afcd047264927219ba63d67645be42399ea5916cdbef5395da56c',
                                 'energies': 'ca8148812e80cf7265c768b935eeeec009caa8a72c0a5d9766130ebc883e3746',
                                 'positions': '9ab0d2414ee4bf01b9304d6b5dc5f3598e3b353af22731cfa6c8ff2ce2517489',
                                 'pressures': 'a19fce0284bf5222120acced6dfa1204de1323b42bf266889174fd4b4a26dfdf',
                                 'rate_acc': '6b557ff42836767de218d6d62033d610caba15cb3e59662da71c7a5f3b11d7eb',
                                 'rate_de': 'fc21c6e6c37c460897e6ccdec2debf2bbf40a984befa63af1e242cb5ad30557a',
                                 'rate_drho': '04b5a668e9cb39a8d2e8a0487d1b107db1c91fed555cc4a6e7cd916a40a14680',
                                 'rate_xsph': '805adfd9f69471fa4bd313bf0cfb504cc8ccff780d0f013de27f394691c191a7',
                                 'velocities': 'daf791cd8c063dde509258c0b4553872c633d8289d1de673c495e69aa444a793'},
                                {'kinetic': '0.008686751285000087',
                                 'rho_sum': '511464.4940267165',
                                 'steps': 100,
                                 'time': '0.005451515116427755',
                                 'v_last': '-0.07045479100341646',
                                 'x0': '0.001692476632379327'}),
 'dam_break_kdk': ({'densities': '2c613493b2c39d6fa7c89dcd7ceac9c77b1f9ea67912940d73eff9960da25e32',
                    'positions': '8b212936ad947cf4e79727e7d0f64217677107d5ecf7d30fbcdf0196240f6238',
                    'pressures': 'd1850ed1e2ba9347da17a3fc7febe34d2180e4a8852040636921afcfdcdb48e4',
                    'rate_acc': '5fb434faf7bb99e1532747a89c0d3f7ac440a8b811fafe11f799e252448e31f3',
                    'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                    'rate_drho': '103a623a34bb687448fdb14ec8599e9f1b4663b39d06a8a3949fa5a51d35ea5f',
                    'rate_xsph': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                    'velocities': '2384adab77d1ed9a017d85408558c12cbc9e7f068e964c13fb3f4f9a55b8eba6'},
                   {'kinetic': '0.0276336185383115',
                    'rho_sum': '512227.5105883513',
                    'steps': 200,
                    'time': '0.010884308360381267',
                    'v_last': '-0.10449302098923177',
                    'x0': '0.001942849798790371'}),
 'dam_break_pec': ({'densities': 'dcab0b5fb7642eb0cbcd3e09fa81d801c251a11fcb8b29d03e2ac2d833f33dac',
                    'positions': '03110a7ee7c59c4c35e1cea8975c98f47e676f24462dcd1a83846210d1b4dc27',
                    'pressures': 'c804237b9975eb1357f6831a8fbd97c303b428d42426e88523e6011633ead211',
                    'rate_acc': '024a8e8f624e114dbf63249311f444246134158c612dc41d08ac30f9ef05ece1',
                    'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                    'rate_drho': '7f1bba5c821a4d1aa0e6c171e339bfebcbecef39d980a1f4ad705ffdfa54ed69',
                    'rate_xsph': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                    'velocities': '565b642d82443b8956387ab0b69f35973e948ef359dd466efa00ab3d25138234'},
                   {'kinetic': '0.027486941950942874',
                    'rho_sum': '512224.25851849775',
                    'steps': 200,
                    'time': '0.010885653506089514',
                    'v_last': '-0.10464096873975402',
                    'x0': '0.001937535063322966'}),
 'drop_impact_2d': ({'densities': '92df06f7b04ec5151a7244ae38c525792cb0d4836f8a43224a83bb8a749672fa',
                     'positions': 'dd71fc01516fdd8b23cc01169f5892d3c923651db2e056408f1fd452e7984659',
                     'pressures': 'ff8247d810b2ae02dec13bcc60d66d9ed1b5f8bac44fd722aa56b2e450d5e266',
                     'rate_acc': '1dcd1ec681f5badf92d71a994e66077ecd92d98f9c40f627018300615e8adfb7',
                     'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                     'rate_drho': 'e0daa554dfe7783cbae13a52b7184c74a27c571d0e29582561df44cd2ad12528',
                     'rate_xsph': '4fcb8c1016296c92b6e04a03162d182b1957c7fd08dec26a00b4e12a563bc4bf',
                     'velocities': 'f4fa0a0955593284374b1d6f3a08438eadc9e49338b78683f057feb4a1be1de1'},
                    {'kinetic': '0.04521384232805214',
                     'rho_sum': '201168.41588189587',
                     'steps': 300,
                     'time': '0.0003204425338194418',
                     'v_last': '-2.793449884760904',
                     'x0': '0.00016594168583930453'}),
 'drop_impact_3d': ({'densities': 'fda6fcb4ad905b640bd5d68835f39e0944dfbf6203002be6adf8d775edbcedb1',
                     'positions': '7f25abe599caeecf706cb0fb939e5946aa7c0bba02df235a1e3ce84ecf74436c',
                     'pressures': 'a57dc42cda8201bdeb34db726393b336f7deed2584cacb4677626112b53871f0',
                     'rate_acc': 'b0a261a8ce33f41aeaedd265771418529eabe202d5225725f185782f549b20de',
                     'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                     'rate_drho': 'b69440c93cb7dd310385d8bc797fe1beb99688ad57e237faae02d048f9b98cfb',
                     'rate_xsph': '114683c22d81419d99d6514cae6e4bbf3cb9dfc32e51b2867890cc09c93d29a9',
                     'velocities': '77f847b0c2cdda651ad3172ee0aa92439ea4ccbafbcd9c9e3865345f017e82bf'},
                    {'kinetic': '0.00016248344777105558',
                     'rho_sum': '264002.0470904886',
                     'steps': 40,
                     'time': '8.759013727358258e-05',
                     'v_last': '-2.895606602639147',
                     'x0': '7.112828668401819e-05'}),
 'oscillating_drop_csf': ({'densities': '6a72c46f01f73c7497c712e91697161bdd7712948e1a28c8b2577020d75a3ed4',
                           'positions': 'c646f23e706df5eab2566ebf89b02c2553ce2f0d6284430d5e8b943219a184b6',
                           'pressures': '87274ca2ae74de93726b93dabdeeb4cab3dc25066ae24a7a6d1b1a11825bed75',
                           'rate_acc': 'afb2e57e57bf76446399636e9a78aa77e9814640c169f74b6863d72ca74f20f1',
                           'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                           'rate_drho': 'eff2e300538b40fda67825f3e36e6e488cdaf2c8a0260ece1de759b1d597aad1',
                           'rate_xsph': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                           'velocities': '2df34732d60219783d83fbad899b7fe8e147fd78998860fd9bf55586d201334b'},
                          {'kinetic': '4.4525419366707276e-07',
                           'rho_sum': '315042.7636045053',
                           'steps': 150,
                           'time': '0.0012352469644871583',
                           'v_last': '0.0010971646018360314',
                           'x0': '5.8494411445391435e-05'})}


@pytest.mark.parametrize("case", list(CASES))
def test_bits_unchanged(case):
    digest, numbers = _fingerprint(CASES[case])
    want_digest, want_numbers = EXPECTED[case]
    assert numbers == want_numbers
    assert digest == want_digest


if __name__ == "__main__":
    import pprint

    pprint.pprint({case: _fingerprint(make) for case, make in CASES.items()}, width=110)
