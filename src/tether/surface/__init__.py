"""Surfaces of revolution: panelled meridians, analytic test shapes, membrane mechanics."""
