"""Trackers: importing this package registers every built-in tracker."""
