$schema: "https://json-schema.org/draft/2020-12/schema"
title: vbishm study configuration
description: >-
  Every key of a study. Units: m, kg, N, s, Hz; severity is the fraction of EI lost.
  See config/README.md for the meaning of each key.
type: object
additionalProperties: false
required: [study]
properties:
  study:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    maxLength: 100
    description: >-
      name of the results folder, results/<study>/; required, so that a study never writes into
      another's folder by default (letters, digits and _.-, starting with a letter or digit)
  bridge:
    type: object
    additionalProperties: false
    default: {}
    properties:
      span: {type: number, exclusiveMinimum: 0, default: 50.0}
      flexural_rigidity: {type: number, exclusiveMinimum: 0, default: 6.96e+10}
      mass_per_length: {type: number, exclusiveMinimum: 0, default: 6818.5}
      damping_ratio: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.05}
      n_elements: {type: integer, minimum: 2, default: 50}
      n_modes: {type: integer, minimum: 1, default: 2}
      spans:
        type: array
        description: >-
          Span lengths, m, left to right; they sum to bridge.span. Absent: one span of bridge.span.
          Every span is a whole number of the girder's elements (bridge.span / bridge.n_elements).
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
      supports:
        type: array
        description: >-
          One support per span end, left to right: vertical (N/m) and rotational (N m/rad)
          stiffness, each a number >= 0 or 'rigid'. Absent: every support pinned (vertical rigid,
          rotational 0).
        minItems: 2
        items:
          type: object
          additionalProperties: false
          properties:
            vertical: {oneOf: [{type: number, minimum: 0}, {const: rigid}]}
            rotational: {oneOf: [{type: number, minimum: 0}, {const: rigid}]}
  vehicle:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      Operational keys (speed, speed_variation, mass_variation) and the keys of the
      chosen model; keys of other models are ignored. Model defaults live in the library.
    properties:
      model:
        type: string
        enum: [half_car, quarter_car, sprung_mass, moving_force, rigid_truck, articulated_truck]
        default: half_car
      speed: {type: number, exclusiveMinimum: 0, default: 10.0}
      speed_variation: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0}
      mass_variation: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0}
      # half_car (two values per list: front, rear) and the trucks (one value per axle)
      body_mass: {type: number, exclusiveMinimum: 0}
      pitch_inertia: {type: number, exclusiveMinimum: 0}
      axle_masses: {$ref: "#/$defs/list_positive"}
      suspension_stiffness:
        oneOf: [{$ref: "#/$defs/list_positive"}, {type: number, exclusiveMinimum: 0}]
      suspension_damping:
        oneOf: [{$ref: "#/$defs/list_nonnegative"}, {type: number, minimum: 0}]
      tyre_stiffness:
        oneOf: [{$ref: "#/$defs/list_positive"}, {type: number, exclusiveMinimum: 0}]
      axle_distances: {$ref: "#/$defs/pair_positive"}
      # rigid_truck and articulated_truck
      axle_spacings: {$ref: "#/$defs/list_positive"}
      centre_of_gravity: {type: number, minimum: 0}
      tractor_axles: {type: integer, minimum: 1}
      tractor_mass: {type: number, exclusiveMinimum: 0}
      tractor_inertia: {type: number, exclusiveMinimum: 0}
      tractor_centre_of_gravity: {type: number, minimum: 0}
      trailer_mass: {type: number, exclusiveMinimum: 0}
      trailer_inertia: {type: number, exclusiveMinimum: 0}
      trailer_centre_of_gravity: {type: number, minimum: 0}
      hinge: {type: number, minimum: 0}
      # quarter_car
      axle_mass: {type: number, exclusiveMinimum: 0}
      # sprung_mass
      mass: {type: number, exclusiveMinimum: 0}
      stiffness: {type: number, exclusiveMinimum: 0}
      damping: {type: number, minimum: 0}
      # moving_force
      force: {type: number, exclusiveMinimum: 0}
  roughness:
    type: object
    additionalProperties: false
    default: {}
    properties:
      k: {type: [number, "null"], exclusiveMinimum: 0, maximum: 10}
      iso_class: {type: [string, "null"], enum: [A, B, C, D, E, F, G, H, null]}
      smooth: {type: boolean, default: false}
      spatial_frequency:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [0.02, 4.0]
      approach_length: {type: number, minimum: 0, default: 20.0}
      per_passage: {type: boolean, default: true}
  simulation:
    type: object
    additionalProperties: false
    default: {}
    properties:
      time_step: {type: number, exclusiveMinimum: 0, default: 0.001}
      sampling_rate: {type: number, exclusiveMinimum: 0, default: 100.0}
      free_vibration: {type: number, minimum: 0, default: 0.0}
      noise_ratio: {type: number, minimum: 0, maximum: 1, default: 0.0}
      displacement_noise_ratio:
        type: number
        minimum: 0
        maximum: 1
        default: 0.02
        description: >-
          displacement sensors' noise std as a fraction of each displacement record's RMS
      vehicle_channels:
        type: array
        items: {type: string}
        uniqueItems: true
        description: >-
          drive-by records: the crossing vehicle's DOFs carrying an accelerometer, by the vehicle
          model's names (half car: body_bounce, body_pitch, front_axle, rear_axle); stored in the
          passage file
      vehicle_noise_ratio:
        type: number
        minimum: 0
        maximum: 1
        description: the vehicle accelerometers' noise std over each record's RMS (absent, noise_ratio)
      strain_gauge_depth:
        type: [number, "null"]
        description: >-
          a strain gauge at every sensor, this far below the neutral axis (m; negative above it);
          the passage file then stores each sensor's strain (m/m, tension positive); null or absent: no gauges
      strain_noise_ratio:
        type: number
        minimum: 0
        maximum: 1
        description: >-
          the strain gauges' noise std as a fraction of each strain record's RMS (0.02 is about
          0.5 microstrain on the default passage's midspan peak of 25: a foil gauge's resolution); absent: 0.02
      wheel_deflection:
        type: boolean
        description: >-
          the crossing vehicle carries a deflectometer at its front wheel (a traffic speed
          deflectometer's or laser vibrometer's record, the road's profile differenced out); the
          passage file then stores the deck's deflection under that wheel (m); absent: false
      wheel_deflection_noise_ratio:
        type: number
        minimum: 0
        maximum: 1
        description: >-
          the deflectometer's noise std as a fraction of its record's RMS; absent: 0.02
  environment:
    type: object
    additionalProperties: false
    description: >-
      the weather (vbishm.simulation.environment): without this section every passage sees one constant
      temperature, at which bridge.flexural_rigidity holds; with it each passage has a time
      in the campaign, a deck temperature and EI(T)
    properties:
      temperature:
        type: object
        additionalProperties: false
        default: {}
        properties:
          mean: {type: number, default: 10.0, description: "annual mean, °C"}
          seasonal_amplitude: {type: number, minimum: 0, default: 10.0, description: "°C"}
          daily_amplitude: {type: number, minimum: 0, default: 4.0, description: "°C"}
          coldest_day: {type: number, minimum: 1, maximum: 366, default: 20.0}
          coldest_hour: {type: number, minimum: 0, exclusiveMaximum: 24, default: 5.0}
          weather_std: {type: number, minimum: 0, default: 3.0, description: "°C"}
          weather_days: {type: number, exclusiveMinimum: 0, default: 3.0, description: "days"}
          sensor_noise: {type: number, minimum: 0, default: 0.2, description: "°C"}
      campaign:
        type: object
        additionalProperties: false
        default: {}
        properties:
          start: {type: string, default: "2025-01-01", description: "ISO date"}
          duration_days: {type: number, exclusiveMinimum: 0, default: 365.0}
          schedule: {type: string, enum: [random, timeline], default: random}
          passages_per_day: {type: number, exclusiveMinimum: 0, default: 2.0, description: "timeline"}
          baseline_days: {type: number, minimum: 0, default: 0.0, description: "timeline: the healthy reference period"}
      stiffness:
        type: object
        additionalProperties: false
        default: {}
        properties:
          reference_temperature: {type: number, default: 10.0, description: "°C at which bridge.flexural_rigidity holds"}
          coefficient: {type: number, default: -0.003, description: "dEI/EI per °C"}
          transition: {type: number, default: 0.0, description: "°C"}
          freezing_coefficient: {type: number, minimum: 0, default: 0.0, description: "dEI/EI per °C below transition"}
  traffic:
    type: object
    additionalProperties: false
    required: [classes, speed]
    description: >-
      a fleet (vbishm.simulation.traffic): each passage draws a vehicle class by its share, a gross weight
      from the class's distribution and a speed; without this section every passage is the
      vehicle section's one vehicle. With it, the vehicle section's keys are not used.
    properties:
      classes:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [share, gross_weight]
          properties:
            share: {type: number, exclusiveMinimum: 0, maximum: 1}
            vehicle:
              description: a vehicle section (model and its keys) without the operational keys
              type: object
              default: {}
            gross_weight:
              type: object
              additionalProperties: false
              required: [range, modes]
              properties:
                range: {$ref: "#/$defs/pair_nonnegative"}
                modes:
                  type: array
                  minItems: 1
                  items:
                    type: object
                    additionalProperties: false
                    required: [share, mean]
                    properties:
                      share: {type: number, exclusiveMinimum: 0, maximum: 1}
                      mean: {type: number, exclusiveMinimum: 0}
                      std: {type: number, minimum: 0, default: 0.0}
      speed:
        type: object
        additionalProperties: false
        required: [range, mean]
        properties:
          range: {$ref: "#/$defs/pair_nonnegative"}
          mean: {type: number, exclusiveMinimum: 0}
          std: {type: number, minimum: 0, default: 0.0}
      flow:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          heavy vehicles per hour in each lane (vbishm.simulation.traffic.Flow): the first to arrive in a
          lane while a passage's vehicle is on the bridge shares it; absent or 0: one vehicle per
          passage
        properties:
          following: {type: number, minimum: 0, default: 0.0, description: "vehicles/h behind, in the passage's lane"}
          opposing: {type: number, minimum: 0, default: 0.0, description: "vehicles/h in the other lane, the other way"}
          min_headway: {type: number, exclusiveMinimum: 0, default: 2.0, description: "s, front to front in a lane"}
  sensors:
    type: array
    items: {type: number}
    minItems: 1
    uniqueItems: true
    default: [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
  damage:
    type: object
    additionalProperties: false
    default: {}
    properties:
      length: {type: number, exclusiveMinimum: 0, default: 1.0}
      cases:
        type: object
        description: >-
          name: centre of the damaged zone (m), or a list of centres; or {centre, length} and/or
          {support, bearing}: damage at a bearing (support counted from 0 at the first; bearing
          seized or softened, severity on config/README.md's scale)
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_-]*$", not: {const: healthy}}
        additionalProperties:
          oneOf:
            - {type: number}
            - {type: array, items: {type: number}, minItems: 1}
            - type: object
              additionalProperties: false
              anyOf: [{required: [centre]}, {required: [support]}]
              properties:
                centre:
                  oneOf: [{type: number}, {type: array, items: {type: number}, minItems: 1}]
                length: {type: number, exclusiveMinimum: 0}
                support: {type: integer, minimum: 0}
                bearing: {type: string, enum: [seized, softened]}
        default: {D1: 25.0, D2: 12.5, D3: 37.5}
      severities:
        type: array
        items:
          type: number
          exclusiveMinimum: 0
          maximum: 0.9
          description: beyond 0.9 a zone is a hinge, not a stiffness loss (config/README.md)
        minItems: 1
        uniqueItems: true
        default: [0.2, 0.4, 0.6]
  observations:
    type: object
    additionalProperties: false
    default: {}
    properties:
      baseline: {type: integer, minimum: 1, default: 20}
      test: {type: integer, minimum: 1, default: 10}
      seed: {type: integer, minimum: 0, maximum: 9223372036854775807, default: 2024}
  features:
    type: object
    additionalProperties: false
    default: {}
    properties:
      arima:
        type: object
        additionalProperties: false
        default: {}
        properties:
          order:
            type: array
            items: {type: integer, minimum: 0}
            minItems: 3
            maxItems: 3
            default: [3, 0, 2]
          trend: {type: string, enum: [c], default: c}
          engine: {type: string, enum: [kalman, statsmodels], default: kalman}
      deflection:
        type: object
        additionalProperties: false
        default: {}
        description: the quasi-static deflection feature family (location)
        properties:
          enabled: {type: boolean, default: true}
          source: {type: string, enum: [displacement, acceleration], default: displacement}
          cutoff: {type: number, exclusiveMinimum: 0, default: 1.0}
          position_step: {type: number, exclusiveMinimum: 0, default: 0.5}
          speed_error: {type: number, minimum: 0, exclusiveMaximum: 0.5, default: 0.0}
          conditioning: {type: string, enum: [auto, none, influence_line], default: auto}
          axle_load_error: {type: number, minimum: 0, exclusiveMaximum: 0.5, default: 0.05}
      plugins:
        type: object
        description: >-
          feature families of a user's own (docs/extending.md), by the name their results carry;
          the config names code to import, so it is as trusted as a Snakefile
        default: {}
        propertyNames: {pattern: "^[a-z][a-z0-9_]{0,30}$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [family]
          properties:
            family:
              type: string
              description: an installed vbishm.families entry point, or module:function
              pattern: "^[A-Za-z_][A-Za-z0-9_.]*(:[A-Za-z_][A-Za-z0-9_]*)?$"
            params: {type: object, default: {}, description: the family's keyword arguments}
            enabled: {type: boolean, default: true}
            detector:
              type: string
              default: mahalanobis
              description: >-
                mahalanobis (the built-in detection with the study's compensation), an installed
                vbishm.detectors entry point, or module:Class (fit / score / threshold)
              pattern: "^[A-Za-z_][A-Za-z0-9_.]*(:[A-Za-z_][A-Za-z0-9_]*)?$"
            detector_params: {type: object, default: {}, description: the detector's keyword arguments}
      allow_any_module:
        type: boolean
        default: false
        description: >-
          import a plug-in's module:function from anywhere on the path, not only from an
          installed package or the study's folder
      order_selection:
        type: object
        additionalProperties: false
        default: {}
        properties:
          records: {type: integer, minimum: 1, default: 4}
          max_p: {type: integer, minimum: 0, maximum: 8, default: 4}
          max_q: {type: integer, minimum: 0, maximum: 8, default: 3}
          d: {type: array, items: {type: integer, minimum: 0, maximum: 2}, default: [0, 1]}
  detection:
    type: object
    additionalProperties: false
    default: {}
    properties:
      existence_sensor: {type: number, default: 25.0}
      reference: {type: string, enum: [baseline, in_sample], default: baseline}
      also_in_sample:
        type: boolean
        default: false
        description: also evaluate with the in-sample reference (results/<study>/in_sample/), side by side
      covariance: {type: string, enum: [sample, ledoit_wolf], default: sample}
      deflection_nuisance:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          the deflection family's subspace detector (vbishm.detection.deflection.subspace): the baseline's
          leading healthy directions removed from every passage and template
        properties:
          components:
            oneOf:
              - {type: integer, minimum: 0}
              - {type: string, enum: [auto]}
            default: 0
            description: "directions removed; 0: none; auto: the fewest explaining variance_explained"
          variance_explained: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.99}
      several_vehicles:
        type: string
        enum: [keep, exclude]
        default: keep
        description: >-
          with traffic.flow: keep the passages another vehicle shared in the ARIMA family, or
          exclude them (the deflection family fits every vehicle weighed and keeps them)
      threshold:
        type: object
        additionalProperties: false
        default: {}
        properties:
          method: {type: string, enum: [f, chi2, empirical], default: f}
          level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.99}
      zones:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          How many damaged zones the deflection family may report, and how sure each must be
          (see config/README.md).
        properties:
          max: {type: integer, default: 3, description: largest number of zones tried}
          false_zone_rate: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.05}
          confidence: {type: number, exclusiveMinimum: 0.5, exclusiveMaximum: 1, default: 0.95}
          separation: {type: number, exclusiveMinimum: 0, default: 3.0}
          model_error: {type: number, minimum: 0, maximum: 1, default: 0.015}
          bearings:
            type: [boolean, "null"]
            description: >-
              also ask whether a bearing's change explains each established state better than a
              zone; absent or null: on every girder but one simple span
      compensation:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          removing the weather from the ARIMA family's distances (vbishm.detection.arima.compensation);
          the plain distance's rates are kept beside the compensated ones
        properties:
          method: {type: string, enum: [none, regression, latent], default: none}
          piecewise: {type: boolean, default: false, description: "regression: a second slope below transition"}
          transition: {type: number, default: 0.0, description: "°C"}
          components:
            oneOf:
              - {type: integer, minimum: 1}
              - {type: string, enum: [auto]}
            default: auto
            description: "latent: directions removed, or auto (by variance_explained)"
          variance_explained: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.9}
          regimes:
            type: integer
            default: 1
            description: >-
              most clusters of the healthy reference, each its own Gaussian, 1 to 3 (checked by
              vbishm.detection.arima.compensation, which names the key); a passage's distance is the
              nearest one's (vbishm.detection.arima.regimes)
  grid:
    type: object
    default: {}
    description: >-
      A detectability map: dotted keys of bridge/vehicle/roughness/simulation (or two levels of
      environment, e.g. environment.temperature.seasonal_amplitude), each with the list of values
      to cross; every combination is a cell (a wildcard of its own).
    propertyNames: {pattern: "^((bridge|vehicle|roughness|simulation)\\.[a-z_]+|environment\\.[a-z_]+\\.[a-z_]+)$"}
    additionalProperties:
      type: array
      items: {type: number}
      minItems: 1
      uniqueItems: true
  source:
    type: string
    enum: [simulated, measured]
    default: simulated
    description: >-
      where the passages come from. simulated: the simulation stage; measured: one ingest job
      per record of measured.manifest, the rest of the workflow unchanged
  measured:
    type: object
    additionalProperties: false
    default: {}
    description: records of a measured study (source measured); see config/README.md
    properties:
      events:
        type: object
        additionalProperties: false
        description: >-
          how python -m vbishm.split finds crossings in continuous records (vbishm.measured.crossings.events);
          absent keys take EventSpec's defaults
        properties:
          cutoff: {type: number, exclusiveMinimum: 0, description: the trigger's low-pass corner, Hz}
          threshold: {type: number, exclusiveMinimum: 0, description: noise std the quasi-static part must exceed}
          pre: {type: number, minimum: 0, description: s kept before the trigger rises}
          post: {type: number, minimum: 0, description: s kept after it falls (and after the rear axle's exit)}
          merge: {type: number, minimum: 0, description: triggers closer than this (s) are one event}
          speeds:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
            description: the speeds searched, m/s
          offset_step: {type: number, exclusiveMinimum: 0, description: trial axles' spacing, m}
          max_length: {type: number, exclusiveMinimum: 0, description: the longest vehicle, m}
          axle_merge: {type: number, exclusiveMinimum: 0, description: trial loads closer than this (m) are one axle}
          axle_share: {type: number, minimum: 0, maximum: 1, description: an axle's least share of the load}
          modes: {type: integer, minimum: 0, description: the bridge's modes projected out of the fit}
          envelope: {type: number, exclusiveMinimum: 0, description: their envelopes' knot spacing, s}
      manifest:
        type: string
        description: CSV or YAML, one row per record (file, state, role, order, speed, weight)
      time_column:
        type: [string, "null"]
        default: time
        description: >-
          the records' time column: seconds or ISO 8601 timestamps; null for records without one
          (measured.sampling_rate gives the time)
      encoding:
        type: string
        enum: [auto, utf-8, utf-8-sig, cp1252, latin-1]
        default: auto
        description: text encoding of CSV records; auto reads UTF-8 and, failing that, Windows-1252
      ignore:
        type: array
        items: {type: string}
        default: []
        description: columns every record carries that the study does not use
      sampling_rate:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: Hz, for files without a time column; checked against files with one
      channels:
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [column]
          properties:
            column: {type: string}
            x:
              type: number
              minimum: 0
              description: m from the first support (every quantity but vehicle_acceleration)
            quantity:
              type: string
              enum: [acceleration, displacement, strain, force, inclination, vehicle_acceleration]
              default: acceleration
            dof:
              type: string
              description: the vehicle's degree of freedom a vehicle_acceleration channel records
            units: {type: string}
      select:
        type: object
        additionalProperties: false
        default: {}
        description: records outside these ranges are excluded, and listed in the summary
        properties:
          speed: {$ref: "#/$defs/pair_nonnegative"}
          weight: {$ref: "#/$defs/pair_nonnegative"}
  monitoring:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      the control chart of unknown records (measured studies): an alarm when at least
      exceedances of the last window records exceed the detection threshold
    properties:
      window: {type: integer, minimum: 1, maximum: 1000, default: 5}
      exceedances: {type: integer, minimum: 1, default: 3}
      onset:
        type: object
        additionalProperties: false
        required: [state, day]
        description: >-
          a simulated monitoring campaign (environment.campaign.schedule: timeline): the test
          passages in time order are the healthy state's before day and this state's from it
        properties:
          state: {type: string, description: "a damage state, <case>/<severity>"}
          day: {type: number, description: "days from the campaign's start"}
  passages_per_job:
    oneOf:
      - {type: integer, minimum: 1, maximum: 10000}
      - {const: auto}
    default: auto
    description: >-
      passages simulated (and fitted) per job. auto: sized from the study, so that a job of a
      passage stage computes about 5 s (at most a state's passages); 1: one job, and one
      cached rerun, per passage; more: bundles of one state's consecutive passages. Changes no
      result (top level, so that `--config passages_per_job=50` is a number)
  keep_records:
    type: boolean
    default: true
    description: >-
      keep every passage file (the simulated or ingested records). false: a passage file is
      deleted once its features are fitted (Snakemake temp()), and made again when a rerun
      needs it; the features, detection and figures are kept (top level, for --config)
  plots:
    type: object
    additionalProperties: false
    default: {}
    description: figure styling only; changing it reruns only the figure rules
    properties:
      dpi: {type: integer, minimum: 50, maximum: 1200, default: 200}
      width: {type: number, exclusiveMinimum: 0, default: 6.5}
      height: {type: number, exclusiveMinimum: 0, default: 4.0}
      style: {type: string, default: default}
$defs:
  pair_positive:
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 2
    maxItems: 2
  list_positive:
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 1
  list_nonnegative:
    type: array
    items: {type: number, minimum: 0}
    minItems: 1
  pair_nonnegative:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
