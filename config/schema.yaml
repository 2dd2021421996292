$schema: "https://json-schema.org/draft/2020-12/schema"
description: configuration of the tether reproduction workflow
type: object
properties:
  benchmarks:
    type: object
    properties:
      bie:
        type: object
        properties:
          repeats: {type: integer, minimum: 1}
          quick: {type: boolean}
        required: [repeats, quick]
        additionalProperties: false
    required: [bie]
required: [benchmarks]
