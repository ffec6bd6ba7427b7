"""The thesis studies' short variants as the benchmarks run them: ``--set`` items per study.

A data module the benchmarks import as a sibling, as they import ``harness``
(``python benchmarks/NAME.py`` and ``morf-drake bench`` put the folder on the
path): ``behaviour_checksums.py`` and ``compare_defaults.py`` run the same
short variants, so they are written once here. Each list is what the study
file's own header gives as its short variant, with every axis the file has
pinned to one value.
"""

#: E2 (studies/e2_frequency_sweep.yaml).
E2 = ["axes[0].values=0.1,0.3,0.5", "base.duration=3"]
E3_NA = '[duration=4, "controller.adaptation=!NoAdaptation {}"]'
E3 = [
    "axes[0].values=0.05,0.5",
    "base.duration=12",
    f"conditions[1].set={E3_NA}",
    f"conditions[2].set={E3_NA[:-1]}, robot.supply_voltage=15.5]",
    "record.window=4",
]
E4 = [
    "seeds=2",
    "base.duration=4",
    "axes[0].values=[sled_light]",
    "axes[1].values=[1.0]",
    "axes[2].values=[0.08]",
    "axes[3].values=[12.0]",
    "axes[4].values=[[BC]]",
    "axes[5].values=[0.28]",
    "axes[6].values=[[{time: 1.5, reduction: 1.5}, {time: 3.0, reduction: 0}]]",
    "axes[7].values=[MX-106]",
    "axes[8].values=[0.05]",
    "axes[9].values=[0.05]",
    "record.window=4",
]
E5_BASE = (
    '[perturbations.sensor_noise_variance=2.4e-6, "controller.tracking_error={joints: [BC0], '
    'form: amplitude}", "perturbations.supply=[{time: 2.5, voltage: 12.8}, {time: 4.0, '
    'voltage: 15.5}]"]'
)
E5_CONDITIONS = (
    '[{name: DIL, set: ["controller.adaptation=!DualIntegralLearner {parameter_set: '
    'paper2_morf, bias: 0.008, start_delay_steps: 150, phi_max: 0.6}", controller.phi0=0.33]}, '
    '{name: AFDC, set: ["controller.adaptation=!Afdc {phase_shift: 0.6283185307179586, '
    'phi_min: 0.03, phi_max: 0.6}", controller.phi0=0.33]}]'
)
E5 = [
    "seeds=2",
    "base.duration=5",
    f"base.set={E5_BASE}",
    f"conditions={E5_CONDITIONS}",
    "record.window=5",
]
E6 = [
    'conditions[0].set=[duration=12, "perturbations.blocks[0].start=7", '
    '"perturbations.blocks[0].end=9"]',
    "conditions[1].set=[duration=24, controller.adaptation.start_delay_steps=60, "
    '"perturbations.supply=[{time: 8.0, voltage: 12.8}, {time: 13.0, voltage: 15.5}]", '
    '"perturbations.blocks[0].start=18", "perturbations.blocks[0].end=21"]',
]
E7 = [
    'base.set=[duration=20, "perturbations.blocks[0].start=12", "perturbations.blocks[0].end=15"]'
]

#: Study file (under studies/) and its short variant's --set items, by name.
SHORT_STUDIES: dict[str, tuple[str, list[str]]] = {
    "e2": ("e2_frequency_sweep.yaml", E2),
    "e3": ("e3_dil_convergence.yaml", E3),
    "e4": ("e4_mechanism_comparison.yaml", E4),
    "e5": ("e5_supply_drop.yaml", E5),
    "e6": ("e6_dil_perturbations.yaml", E6),
    "e7": ("e7_gummiarm_block.yaml", E7),
}
