site_name: uw_dataset
site_description: Synthetic underwater visual-inertial benchmark sequences with exact ground truth
docs_dir: docs
site_dir: build/site
strict: true
nav:
  - Home: index.md
  - Writing a scenario: scenario-guide.md
  - Scenario reference: scenario.md
  - Vehicle and sensors: vehicle.md
  - Outputs: outputs.md
  - The underwater world: world.md
  - Rendering: rendering.md
  - Underwater realism: realism.md
  - The camera: camera.md
  - Many workers: cluster.md
  - ROS 2: ros.md
  - Scoring an estimator: benchmarking.md
  - Benchmarks: benchmarks.md
  - Reliability: reliability.md
  - Development: development.md
  - Design facts: design.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
