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
    "dam_break": lambda: (scenes.dam_break(dx=A / 16, integrator="midpoint"), 200),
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
 'drop_impact_2d': ({'densities': '30d35da6c5bd984b41071e2d9f5ec9f5d8dcfc13d0b0f75556123fb34281c70f',
                     'positions': 'd856186fa028b13bbfc9c23b9cee7d9d4323591f8a6ab148a88570f3a6d4c465',
                     'pressures': '112da1ebaf8be5e43c15b237eff9450be25696c730fcd2b65f976e9a5c71d2a0',
                     'rate_acc': 'f2ad2b2f218332b5fb3885a7c267b32b1751b2e6d627d78e0aa7af550f248bc8',
                     'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                     'rate_drho': 'd9426a8b722614888d7db75dc472fb4133efbc54e8080a9944c9f0dcbd25d46e',
                     'rate_xsph': 'f25c6845b26ba33efe597112de04071f589323525d2be4c89d286e874fcd09f5',
                     'velocities': 'e41c4bb4265b4d8f075df871ecb0cbbde8cc5b5cd6aaf795a2854a511bebda84'},
                    {'kinetic': '0.04521352054034592',
                     'rho_sum': '201168.2025531702',
                     'steps': 300,
                     'time': '0.0003204457177761994',
                     'v_last': '-2.7934755628807966',
                     'x0': '0.00016594173783254245'}),
 'drop_impact_3d': ({'densities': '57f4fca2f064c280767d48a8eb1a7aae87a0f63646c5dd5c5d56b3ef74e42264',
                     'positions': 'd09c325c279e6eab913ec51eb0e8088d3436770d2debb005c550bfe3acd81cbf',
                     'pressures': '5b19a48b309e2c28a360fc76202d9b117fcfc7950ddcc5b1fc2f12c3f6abce18',
                     'rate_acc': 'c65fab199c3ff2c3901cb46017a42c5a5b378f8383f8460bfd2ec16194193f38',
                     'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                     'rate_drho': 'e9b5ba9f23125f9dfa6f2014b98d244556a3dffd24ee4947db313bfd9ec05ec2',
                     'rate_xsph': '30a98d5a1541136bb15f46b1dc35685aad7b3eb47a0368dd004a81be6ae90200',
                     'velocities': '783235d4952c84a770f0a9341a782aebcb0f1c7fb1116cec67cba0ed0f11441b'},
                    {'kinetic': '0.0001624834472524423',
                     'rho_sum': '264002.2038087845',
                     'steps': 40,
                     'time': '8.7590153100365e-05',
                     'v_last': '-2.8956510881243624',
                     'x0': '7.112837195598912e-05'}),
 'oscillating_drop_csf': ({'densities': 'f6e4d49c7d9dcf6dd3136df4a8368e040984cf5f76f21fc853fd5ad6e7272071',
                           'positions': 'eb892d348871bada47412df76ed82daa33d63b090e7714d427c7a187cfd852a1',
                           'pressures': '11bb8d7c44128d06f95da13b5ffd125b99a2f99752dbb6c9a63cad66549914da',
                           'rate_acc': '6678c453ca9ebba611f5374f069c4f29850fb647c25bb6121ad2f13466423d81',
                           'rate_de': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                           'rate_drho': 'f374f22ab153b2a0a162fa7faeb3f351c4a201a5c2da252759d2d5179dba1c01',
                           'rate_xsph': 'e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855',
                           'velocities': '5d33b81e605505030005a2c5036ec00e4a7d517a3eb5fcb2e1dab76094ffbbb5'},
                          {'kinetic': '3.9435616180277716e-07',
                           'rho_sum': '315054.3805744741',
                           'steps': 150,
                           'time': '0.001235588034431545',
                           'v_last': '0.0009128881627956479',
                           'x0': '5.6198154934367005e-05'})}


@pytest.mark.parametrize("case", list(CASES))
def test_bits_unchanged(case):
    digest, numbers = _fingerprint(CASES[case])
    want_digest, want_numbers = EXPECTED[case]
    assert numbers == want_numbers
    assert digest == want_digest


if __name__ == "__main__":
    import pprint

    pprint.pprint({case: _fingerprint(make) for case, make in CASES.items()}, width=110)
