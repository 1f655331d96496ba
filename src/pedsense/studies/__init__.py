"""pedsense.studies"""
